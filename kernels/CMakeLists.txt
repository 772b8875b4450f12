# Compute primitives: C++ standard library only.
grconv_library(kernels DEPS Threads::Threads)
foreach(isa AVX2 AVXVNNI AVX512VNNI)
  if(GRCONV_ISA_${isa})
    target_compile_definitions(grconv_kernels PUBLIC GRCONV_HAVE_${isa}=1)
  endif()
endforeach()
