// A camera sending bad frames at its frame rate is not a log flood (FrameSource::log_problem): the first
// problem of each kind is logged, later ones of that kind are held back for kProblemLogIntervalNs and counted.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "drivers/camera/frame_source.hpp"

namespace grconv::camera {
namespace {

class ProblemSource : public FrameSource {
 public:
  explicit ProblemSource(const SourceOptions& o) : FrameSource(o) {}
  std::string describe() const override { return "problems"; }
  bool next(Frame&) override { return false; }
  void problem(bool dropped, const std::string& line) { count_problem(dropped, line, true); }
};

TEST(ProblemLog, TheFirstOfEachKindIsLoggedTheRestCountedAndTheCorruptReasonKept) {
  std::vector<std::string> lines;
  SourceOptions o;
  o.log = [&](const std::string& line) { lines.push_back(line); };
  ProblemSource source(o);
  for (int i = 0; i < 100; ++i)
    source.problem(false, "colour 17." + std::to_string(i) + ": rejected: frame_id of 2" + std::to_string(i % 10) +
                              "0 bytes, more than 128");
  for (int i = 0; i < 50; ++i) source.problem(true, "depth 18." + std::to_string(i) + ": unpaired: dropped");
  ASSERT_EQ(lines.size(), 2u) << "one line per kind, whatever its numbers";
  EXPECT_NE(lines[0].find("more than 128"), std::string::npos);
  EXPECT_NE(lines[1].find("unpaired"), std::string::npos);
  EXPECT_EQ(source.corrupt(), 100u);
  EXPECT_EQ(source.dropped(), 50u);
  // The drops after it do not hide why the corrupt count rose.
  EXPECT_NE(source.last_problem().find("more than 128"), std::string::npos) << source.last_problem();
}

}  // namespace
}  // namespace grconv::camera
