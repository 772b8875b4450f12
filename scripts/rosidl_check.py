#!/usr/bin/python3
"""Check hand-written DDS IDL against ROS 2 .msg files, the way rmw_cyclonedds names and lays out the types.

  /usr/bin/python3 scripts/rosidl_check.py --idl FILE.idl [--idl ...] --msg PKG:path/to/Foo.msg [--msg ...]
      [--msg-path DIR ...] [--allow-tighter-bound PKG/Type.field ...]

Every .msg is converted to IDL with Debian's rosidl_adapter (the converter colcon runs) and parsed with
rosidl_parser. The IDL files (and the files they #include) are parsed with rosidl_parser's grammar. For each
message PKG/Foo there must be a struct PKG::msg::dds_::Foo_ (rmw_cyclonedds' name for it on the wire) with the
same fields in the same order, the same types and the same bounds (strings, sequences, arrays); nested types
map PKG/Bar to PKG::msg::dds_::Bar_. Its constants must be those of the IDL module PKG::msg::Foo_Constants.

Messages used by a --msg but not given as --msg (std_msgs/Header, builtin_interfaces/Time) are looked up as
DIR/PKG/msg/Name.msg under each --msg-path (default: ros2/ros2_std_msgs next to this script's repository)
and checked the same way. A struct in any PKG::msg::dds_ module of the IDL without a .msg is an error, as is a
keyed member (@key): a .msg type has no key, and a keyed type would not match a ROS 2 reader. Include guards
(#ifndef/#define/#endif lines, which idlc needs where two included files include a third) are ignored.

--allow-tighter-bound PKG/Type.field accepts a bounded string or sequence in the IDL where the .msg has an
unbounded one (same CDR on the wire; the bounded side only refuses longer data); so does a line PKG/Type.field
in a file tighter_bounds.txt in a --msg-path folder (for ros2/ros2_std_msgs: std_msgs/Header.frame_id). A
different bound between two bounded types is always an error. Constants only in the IDL are accepted for messages that are not given
as --msg (a dependency's .msg cannot be changed, the IDL may name its bounds).

Exit status: 0 when everything agrees, 1 with every difference printed otherwise, 2 for unusable input.
"""
import argparse
import functools
import pathlib
import re
import sys
import tempfile

try:
    from lark import Token, Tree
    from rosidl_adapter.parser import parse_message_string
    from rosidl_adapter.resource import expand_template
    import rosidl_parser.parser as rp
    from rosidl_parser.definition import (AbstractNestedType, Array, BasicType, BoundedSequence, BoundedString,
                                          BoundedWString, Message, NamedType, NamespacedType, UnboundedSequence,
                                          UnboundedString, UnboundedWString)
except ImportError as e:  # pragma: no cover - depends on the host
    sys.exit(f'rosidl_check: {e}; run it with /usr/bin/python3 (Debian package python3-rosidl)')

REPO = pathlib.Path(__file__).resolve().parent.parent
DEFAULT_MSG_PATH = REPO / 'ros2' / 'ros2_std_msgs'


class InputError(Exception):
    pass


# ---------------------------------------------------------------------------------------------------------------
# Type names, printed the way the IDL spells them.

def type_str(t):
    if isinstance(t, BasicType):
        return t.typename
    if isinstance(t, NamespacedType):
        return '::'.join(list(t.namespaces) + [t.name])
    if isinstance(t, BoundedString):
        return f'string<{t.maximum_size}>'
    if isinstance(t, UnboundedString):
        return 'string'
    if isinstance(t, BoundedWString):
        return f'wstring<{t.maximum_size}>'
    if isinstance(t, UnboundedWString):
        return 'wstring'
    if isinstance(t, Array):
        return f'{type_str(t.value_type)}[{t.size}]'
    if isinstance(t, BoundedSequence):
        return f'sequence<{type_str(t.value_type)}, {t.maximum_size}>'
    if isinstance(t, UnboundedSequence):
        return f'sequence<{type_str(t.value_type)}>'
    return repr(t)


def to_dds(t):
    """A type of the adapter's IDL (PKG::msg::Foo) as rmw_cyclonedds names it (PKG::msg::dds_::Foo_)."""
    if isinstance(t, NamespacedType):
        return NamespacedType(list(t.namespaces) + ['dds_'], t.name + '_')
    if isinstance(t, Array):
        return Array(to_dds(t.value_type), t.size)
    if isinstance(t, BoundedSequence):
        return BoundedSequence(to_dds(t.value_type), t.maximum_size)
    if isinstance(t, UnboundedSequence):
        return UnboundedSequence(to_dds(t.value_type))
    return t


def same_type(expected, found, allow_tighter):
    """True when found (IDL) is expected (.msg); with allow_tighter an unbounded expected may be bounded."""
    if isinstance(expected, UnboundedString) and isinstance(found, BoundedString):
        return allow_tighter
    if isinstance(expected, UnboundedWString) and isinstance(found, BoundedWString):
        return allow_tighter
    if isinstance(expected, UnboundedSequence) and isinstance(found, BoundedSequence):
        return allow_tighter and same_type(expected.value_type, found.value_type, allow_tighter)
    if isinstance(expected, AbstractNestedType) or isinstance(found, AbstractNestedType):
        if type(expected) is not type(found):
            return False
        if isinstance(expected, Array) and expected.size != found.size:
            return False
        if isinstance(expected, BoundedSequence) and expected.maximum_size != found.maximum_size:
            return False
        return same_type(expected.value_type, found.value_type, allow_tighter)
    return expected == found


# ---------------------------------------------------------------------------------------------------------------
# The IDL side: every struct and constant of the given files and of the files they include.

@functools.lru_cache(maxsize=64)
def parse_idl_text(text):
    """rosidl_parser's parse tree of an IDL text (read only; cached: parsing is the slow part of a check)."""
    return rp.get_ast_from_idl_string(text)


def scoped(node, scope, found):
    """Collects the nodes named in found with their module path, in source order. (rosidl_parser's own
    get_module_identifier_values compares subtrees by value, so two equal constants in two modules get the
    first one's module.)"""
    for child in node.children:
        if not isinstance(child, Tree):
            continue
        if child.data in found:
            found[child.data].append((child, scope))
        elif child.data == 'module_dcl':
            scoped(child, scope + [rp.get_first_identifier_value(child)], found)
        else:
            scoped(child, scope, found)


GUARD_LINE = re.compile(r'^[ \t]*#[ \t]*(ifndef|define|endif)\b.*$', re.MULTILINE)


def without_include_guards(text):
    """The text with include-guard lines blanked: idlc needs them where two files include a third (every file
    is loaded once here anyway), rosidl_parser's grammar knows only #include. Lines keep their numbers."""
    return GUARD_LINE.sub('', text)


class IdlModel:
    def __init__(self):
        self.structs = {}    # 'a::b::S' -> [(member name, type, annotations)]
        self.where = {}      # 'a::b::S' -> file
        self.constants = {}  # 'a::b::C' -> (type, value)
        self.files = []

    def load(self, path):
        path = path.resolve()
        if path in self.files:
            return
        if not path.is_file():
            raise InputError(f'{path}: no such IDL file')
        self.files.append(path)
        text = without_include_guards(path.read_text(encoding='utf-8'))
        try:
            tree = parse_idl_text(text)
        except Exception as e:  # lark's errors carry the line and column
            raise InputError(f'{path}: not valid IDL for rosidl_parser: {e}') from e
        for include in tree.find_data('include_directive'):
            name = next(include.children[0].scan_values(rp._find_tokens(None))).value
            self.load(path.parent / name)
        found = {'const_dcl': [], 'struct_def': []}
        scoped(tree, [], found)
        for const_dcl, scope in found['const_dcl']:
            value = rp.get_const_expr_value(const_dcl.children[-1])
            type_ = rp.get_abstract_type_from_const_expr(next(const_dcl.find_data('const_type')), value)
            self.constants['::'.join(scope + [rp.get_child_identifier_value(const_dcl)])] = (type_, value)
        for struct, scope in found['struct_def']:
            name = '::'.join(scope + [rp.get_child_identifier_value(struct)])
            if name in self.structs:
                raise InputError(f'{path}: struct {name} defined twice (also in {self.where[name]})')
            self.structs[name] = self._members(struct, scope, path)
            self.where[name] = path

    def _resolve_int(self, node, scope, path):
        """A positive_int_const: a literal or a (scoped) constant name, looked up as IDL scoping does."""
        literal = list(node.find_data('decimal_literal'))
        if literal:
            return int(''.join(c.value for c in literal[0].children))
        ids = [t.value for t in node.scan_values(rp._find_tokens('IDENTIFIER'))]
        if not ids:
            raise InputError(f'{path}: unsupported bound expression {node}')
        absolute = any(isinstance(c, Tree) and c.data == 'scoped_name' and c.children
                       and isinstance(c.children[0], Tree) and c.children[0].data == 'scoped_name_separator'
                       for c in node.iter_subtrees())
        candidates = [ids] if absolute else [scope[:i] + ids for i in range(len(scope), -1, -1)]
        for c in candidates:
            key = '::'.join(c)
            if key in self.constants:
                value = self.constants[key][1]
                if not isinstance(value, int) or value <= 0:
                    raise InputError(f'{path}: bound {key} = {value!r} is not a positive integer')
                return value
        raise InputError(f'{path}: unknown constant {"::".join(ids)} used as a bound')

    def _resolve_type(self, t, scope, path):
        """Names a struct by its full scope (Grasp_ inside grconv_msgs::msg::dds_ -> that module's Grasp_)."""
        if isinstance(t, AbstractNestedType):
            value = self._resolve_type(t.value_type, scope, path)
            if isinstance(t, Array):
                return Array(value, t.size)
            if isinstance(t, BoundedSequence):
                return BoundedSequence(value, t.maximum_size)
            return UnboundedSequence(value)
        if isinstance(t, NamedType):
            ids = [t.name]
        elif isinstance(t, NamespacedType):
            ids = list(t.namespaces) + [t.name]
        else:
            return t
        for i in range(len(scope), -1, -1):
            key = scope[:i] + ids
            if '::'.join(key) in self.structs:
                return NamespacedType(key[:-1], key[-1])
        raise InputError(f'{path}: unknown type {"::".join(ids)} (declare or #include it before its use)')

    def _members(self, struct, scope, path):
        # rosidl_parser reads a named bound as the name's first identifier; resolve it against our constants.
        original = rp.get_positive_int_const
        rp.get_positive_int_const = lambda n: self._resolve_int(n, scope, path)
        try:
            members = []
            for member in struct.find_data('member'):
                type_ = rp.get_abstract_type_from_type_spec(list(member.find_data('type_spec'))[-1])
                annotations = [a.name for a in rp.get_annotations(member)]
                for declarator in member.find_data('declarator'):
                    t = type_
                    child = declarator.children[0]
                    if child.data == 'array_declarator':
                        sizes = list(child.find_data('fixed_array_size'))
                        if len(sizes) != 1:
                            raise InputError(f'{path}: multidimensional arrays have no .msg form')
                        t = Array(t, self._resolve_int(next(sizes[0].find_data('positive_int_const')), scope,
                                                       path))
                    members.append((rp.get_first_identifier_value(declarator), self._resolve_type(t, scope, path),
                                    annotations))
            return members
        finally:
            rp.get_positive_int_const = original


# ---------------------------------------------------------------------------------------------------------------
# The .msg side, through rosidl_adapter exactly as colcon would convert it.

def msg_to_idl_message(pkg, msg_file, workdir):
    msg_file = msg_file.resolve()
    if not msg_file.is_file() or msg_file.suffix != '.msg':
        raise InputError(f'{msg_file}: no such .msg file')
    package_dir = msg_file.parent.parent if msg_file.parent.name == 'msg' else msg_file.parent
    out = pathlib.Path(workdir) / pkg
    out.mkdir(parents=True, exist_ok=True)
    try:
        # rosidl_adapter.msg.convert_msg_to_idl without its progress lines (empy's stdout proxy does not
        # survive contextlib.redirect_stdout): the same parser, the same template.
        relative = msg_file.relative_to(package_dir)
        msg = parse_message_string(pkg, relative.stem, msg_file.read_text(encoding='utf-8'))
        idl = out / relative.with_suffix('.idl').name
        expand_template('msg.idl.em', {'pkg_name': pkg, 'relative_input_file': relative.as_posix(), 'msg': msg},
                        idl, encoding='iso-8859-1')
        content = rp.extract_content_from_ast(parse_idl_text(idl.read_text(encoding='iso-8859-1')))
    except Exception as e:
        raise InputError(f'{msg_file}: rosidl_adapter/rosidl_parser refused it: {e}') from e
    return content.get_elements_of_type(Message)[0]


def nested_names(message):
    for m in message.structure.members:
        t = m.type.value_type if isinstance(m.type, AbstractNestedType) else m.type
        if isinstance(t, NamespacedType):
            yield t.namespaces[0], t.name


# ---------------------------------------------------------------------------------------------------------------

def tighter_bounds(msg_paths):
    """The fields named in DIR/tighter_bounds.txt of each --msg-path folder ('#' starts a comment)."""
    fields = set()
    for d in msg_paths:
        f = pathlib.Path(d) / 'tighter_bounds.txt'
        if f.is_file():
            for line in f.read_text(encoding='utf-8').splitlines():
                line = line.split('#', 1)[0].strip()
                if line:
                    fields.add(line)
    return fields


def check(idl_files, msgs, msg_paths, allowed):
    """Returns the list of differences."""
    problems = []
    allowed = set(allowed) | tighter_bounds(msg_paths)
    model = IdlModel()
    for f in idl_files:
        model.load(pathlib.Path(f))

    with tempfile.TemporaryDirectory(prefix='rosidl_check_') as work:
        messages = {}  # (pkg, Name) -> (Message, given)
        pending = []
        for pkg, path in msgs:
            name = pathlib.Path(path).stem
            if (pkg, name) in messages:
                raise InputError(f'{pkg}/{name} given twice')
            messages[(pkg, name)] = (msg_to_idl_message(pkg, pathlib.Path(path), work), True)
            pending.append((pkg, name))
        while pending:
            message = messages[pending.pop()][0]
            for dep in nested_names(message):
                if dep in messages:
                    continue
                found = [d / dep[0] / 'msg' / f'{dep[1]}.msg' for d in msg_paths]
                found = [f for f in found if f.is_file()]
                if not found:
                    problems.append(f'{dep[0]}/{dep[1]}: used by a message but neither given as --msg nor found '
                                    f'under --msg-path {", ".join(map(str, msg_paths))}')
                    messages[dep] = (None, False)
                    continue
                messages[dep] = (msg_to_idl_message(dep[0], found[0], work), False)
                pending.append(dep)

        for (pkg, name), (message, given) in sorted(messages.items()):
            if message is None:
                continue
            problems += compare(pkg, name, message, given, model, allowed)

    expected = {f'{pkg}::msg::dds_::{name}_' for pkg, name in messages}
    for struct in sorted(model.structs):
        parts = struct.split('::')
        if len(parts) == 4 and parts[1] == 'msg' and parts[2] == 'dds_' and struct not in expected:
            problems.append(f'{struct} ({model.where[struct]}): a struct of a ROS 2 message module without a '
                            f'.msg (give it as --msg {parts[0]}:path/{parts[3].rstrip("_")}.msg)')
    return problems


def compare(pkg, name, message, given, model, allowed):
    problems = []
    struct = f'{pkg}::msg::dds_::{name}_'
    if struct not in model.structs:
        return [f'{struct}: no such struct in the IDL files ({", ".join(map(str, model.files))}); '
                f'{pkg}/{name}.msg needs it']
    found = model.structs[struct]
    expected = [(m.name, to_dds(m.type)) for m in message.structure.members]
    for i in range(max(len(expected), len(found))):
        e = expected[i] if i < len(expected) else None
        f = found[i] if i < len(found) else None
        if e is None:
            problems.append(f'{struct} field {i} `{f[0]}`: expected no field (the .msg ends), '
                            f'found `{type_str(f[1])} {f[0]}`')
            continue
        if f is None:
            problems.append(f'{struct} field {i} `{e[0]}`: expected `{type_str(e[1])} {e[0]}`, found none '
                            f'(the struct ends)')
            continue
        field = f'{pkg}/{name}.{e[0]}'
        if e[0] != f[0] or not same_type(e[1], f[1], field in allowed):
            hint = ''
            if e[0] == f[0] and same_type(e[1], f[1], True):
                hint = f' (same CDR; accept it with --allow-tighter-bound {field})'
            problems.append(f'{struct} field {i} `{e[0]}`: expected `{type_str(e[1])} {e[0]}`, '
                            f'found `{type_str(f[1])} {f[0]}`{hint}')
        if 'key' in f[2]:
            problems.append(f'{struct} field {i} `{f[0]}`: expected no @key (a .msg type is keyless), found @key')

    constants_module = f'{pkg}::msg::{name}_Constants'
    idl_constants = {k[len(constants_module) + 2:]: v for k, v in model.constants.items()
                     if k.startswith(constants_module + '::')}
    for c in message.constants:
        if c.name not in idl_constants:
            problems.append(f'{constants_module}::{c.name}: expected `const {type_str(c.type)} {c.name} = '
                            f'{c.value!r}`, found none')
            continue
        t, v = idl_constants[c.name]
        if t != c.type or v != c.value:
            problems.append(f'{constants_module}::{c.name}: expected `const {type_str(c.type)} = {c.value!r}`, '
                            f'found `const {type_str(t)} = {v!r}`')
    if given:
        names = {c.name for c in message.constants}
        for extra in sorted(set(idl_constants) - names):
            t, v = idl_constants[extra]
            problems.append(f'{constants_module}::{extra}: expected none ({pkg}/{name}.msg has no such '
                            f'constant), found `const {type_str(t)} {extra} = {v!r}`')
    return problems


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument('--idl', action='append', required=True, metavar='FILE.idl')
    ap.add_argument('--msg', action='append', required=True, metavar='PKG:path/to/Foo.msg')
    ap.add_argument('--msg-path', action='append', metavar='DIR',
                    help=f'where DIR/PKG/msg/Name.msg resolves dependencies, in order (default {DEFAULT_MSG_PATH}; '
                    'giving --msg-path replaces it: repeat the option to keep it)')
    ap.add_argument('--allow-tighter-bound', action='append', default=[], metavar='PKG/Type.field')
    args = ap.parse_args(argv)
    msgs = []
    for spec in args.msg:
        pkg, sep, path = spec.partition(':')
        if not sep or not pkg or not path:
            ap.error(f'--msg {spec}: expected PKG:path/to/Foo.msg')
        msgs.append((pkg, path))
    msg_paths = [pathlib.Path(p) for p in (args.msg_path or [DEFAULT_MSG_PATH])]
    try:
        problems = check(args.idl, msgs, msg_paths, set(args.allow_tighter_bound))
    except InputError as e:
        print(f'rosidl_check: {e}', file=sys.stderr)
        return 2
    for p in problems:
        print(p)
    if problems:
        print(f'rosidl_check: {len(problems)} difference(s) between the .msg files and the IDL', file=sys.stderr)
        return 1
    print(f'rosidl_check: {len(msgs)} message(s) and their dependencies agree with '
          f'{", ".join(args.idl)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
