// BVH importer: hierarchy, channel and rotation orders, End Sites, six-channel children, tabs and
// CRLF, frame-count mismatches, malformed and truncated inputs, bounds.
#include <doctest/doctest.h>

#include <regex>
#include <string>

#include "anima/bake/import.h"
#include "anima/core/pose.h"
#include "import_test_util.h"

using namespace anima;
using anima::bake::parse_bvh;

namespace {

// Root with 6 channels, a child with 3 (ZXY), a grandchild leaf with an End Site.
const char* kSimple =
    "HIERARCHY\n"                                                                 // 1
    "ROOT Hips\n"                                                                 // 2
    "{\n"                                                                         // 3
    "  OFFSET 0 0 0\n"                                                            // 4
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"  // 5
    "  JOINT Spine\n"                                                             // 6
    "  {\n"                                                                       // 7
    "    OFFSET 0 10 0\n"                                                         // 8
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"                              // 9
    "    JOINT Head\n"                                                            // 10
    "    {\n"                                                                     // 11
    "      OFFSET 0 5 1\n"                                                        // 12
    "      CHANNELS 3 Zrotation Xrotation Yrotation\n"                            // 13
    "      End Site\n"                                                            // 14
    "      {\n"                                                                   // 15
    "        OFFSET 0 2 0\n"                                                      // 16
    "      }\n"                                                                   // 17
    "    }\n"                                                                     // 18
    "  }\n"                                                                       // 19
    "}\n"                                                                         // 20
    "MOTION\n"                                                                    // 21
    "Frames: 2\n"                                                                 // 22
    "Frame Time: 0.0333333\n"                                                     // 23
    "1 2 3 0 0 0 0 0 0 0 0 0\n"                                                   // 24
    "4 5 6 90 0 0 0 90 0 0 0 0\n";                                                // 25

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

// One joint with the given channel list and one motion line.
std::string single_joint(const std::string& channels, int count, const std::string& values) {
  return "HIERARCHY\nROOT A\n{\n OFFSET 1 2 3\n CHANNELS " + std::to_string(count) + " " +
         channels + "\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n" + values + "\n";
}

glm::vec3 rotate(const glm::quat& q, const glm::vec3& v) { return q * v; }

void check_vec(const glm::vec3& a, const glm::vec3& b, float tol = 1e-5f) {
  CHECK(glm::length(a - b) < tol);
}

std::string error_of(const std::string& text, const std::string& source = "t.bvh") {
  auto r = parse_bvh(text, source);
  REQUIRE_FALSE(r.ok());
  return r.error().message;
}

}  // namespace

TEST_CASE("bvh: simple hierarchy, End Site skipped, rate from Frame Time") {
  auto r = parse_bvh(kSimple, "dir/walk_01.bvh");
  REQUIRE_MESSAGE(r.ok(), r.error().message);
  const Skeleton& s = r->skeleton;
  REQUIRE(s.joint_count() == 3);
  CHECK(s.names()[0] == "Hips");
  CHECK(s.names()[1] == "Spine");
  CHECK(s.names()[2] == "Head");
  CHECK(s.parents()[0] == -1);
  CHECK(s.parents()[1] == 0);
  CHECK(s.parents()[2] == 1);
  check_vec(s.rest_pose()[1].translation, {0, 10, 0});
  check_vec(s.rest_pose()[2].translation, {0, 5, 1});
  REQUIRE(r->clips.size() == 1);
  const Clip& c = r->clips[0];
  CHECK(c.name() == "walk_01");
  CHECK(c.sample_rate() == 30.0f);  // 1 / 0.0333333 snapped
  CHECK(c.frame_count() == 2);
  CHECK(r->warnings.empty());
  // Frame 0: root at (1,2,3), no rotation; children at their offsets.
  check_vec(c.frame(0)[0].translation, {1, 2, 3});
  check_vec(c.frame(0)[1].translation, {0, 10, 0});
  // Frame 1: root Z rotated by 90 degrees, spine X by 90: FK puts the head at
  // root + Rz(90) * (spine offset + Rx(90) * head offset).
  std::vector<Transform> model(3);
  fk_transforms(s, c.frame(1), model);
  // Rx(90): (0,5,1) -> (0,-1,5); plus (0,10,0) -> (0,9,5); Rz(90): (x,y,z) -> (-y,x,z).
  check_vec(model[2].translation, glm::vec3(4, 5, 6) + glm::vec3(-9, 0, 5));
}

TEST_CASE("bvh: rotation channels multiply in the order listed") {
  // Each case: channel order, angles (degrees) in that order, and where it sends +Y and +X,
  // worked out by hand with v' = R(ch1) * R(ch2) * R(ch3) * v.
  struct Case {
    const char* channels;
    const char* values;
    glm::vec3 y_to;
    glm::vec3 x_to;
  };
  const Case cases[] = {
      // Rz(90) Rx(90): y -Rx-> z -Rz-> z;  x -Rx-> x -Rz-> y.
      {"Zrotation Xrotation Yrotation", "90 90 0", {0, 0, 1}, {0, 1, 0}},
      // Rx(90) Rz(90): y -Rz-> -x -Rx-> -x;  x -Rz-> y -Rx-> z.
      {"Xrotation Zrotation Yrotation", "90 90 0", {-1, 0, 0}, {0, 0, 1}},
      // Ry(90) Rx(90): y -Rx-> z -Ry-> x;  x -Rx-> x -Ry-> -z.
      {"Yrotation Xrotation Zrotation", "90 90 0", {1, 0, 0}, {0, 0, -1}},
      // Rx(90) Ry(90) Rz(0): y -> y -Rx-> z;  x -Ry-> -z -Rx-> y.
      {"Xrotation Yrotation Zrotation", "90 90 0", {0, 0, 1}, {0, 1, 0}},
      // Rz(0) Ry(90) Rx(-90): y -Rx-> -z -Ry-> -x;  x -> x -Ry-> -z.
      {"Zrotation Yrotation Xrotation", "0 90 -90", {-1, 0, 0}, {0, 0, -1}},
      // Ry(180) Rz(90) Rx(0): y -Rz-> -x -Ry-> x;  x -Rz-> y -Ry-> y.
      {"Yrotation Zrotation Xrotation", "180 90 0", {1, 0, 0}, {0, 1, 0}},
  };
  for (const Case& k : cases) {
    CAPTURE(k.channels);
    auto r = parse_bvh(single_joint(k.channels, 3, k.values), "rot.bvh");
    REQUIRE_MESSAGE(r.ok(), r.error().message);
    const Transform& t = r->clips[0].frame(0)[0];
    check_vec(rotate(t.rotation, {0, 1, 0}), k.y_to);
    check_vec(rotate(t.rotation, {1, 0, 0}), k.x_to);
    check_vec(t.translation, {1, 2, 3});  // no position channels: the offset
  }
  // A 30-degree single-axis rotation matches the closed form exactly.
  auto r = parse_bvh(single_joint("Yrotation", 1, "30"), "y.bvh");
  REQUIRE(r.ok());
  const glm::quat q = r->clips[0].frame(0)[0].rotation;
  CHECK(q.w == doctest::Approx(std::cos(glm::radians(15.0))).epsilon(1e-6));
  CHECK(q.y == doctest::Approx(std::sin(glm::radians(15.0))).epsilon(1e-6));
}

TEST_CASE("bvh: position channels in any order and position after rotation") {
  auto r = parse_bvh(
      single_joint("Zrotation Xrotation Yrotation Zposition Xposition Yposition", 6, "0 0 0 7 8 9"),
      "p.bvh");
  REQUIRE_MESSAGE(r.ok(), r.error().message);
  check_vec(r->clips[0].frame(0)[0].translation, {8, 9, 7});
  // Only some position channels: the others keep the offset.
  r = parse_bvh(single_joint("Yposition Yrotation", 2, "5 0"), "p.bvh");
  REQUIRE(r.ok());
  check_vec(r->clips[0].frame(0)[0].translation, {1, 5, 3});
}

TEST_CASE("bvh: six-channel child joints take translation from channels") {
  const std::string text =
      "HIERARCHY\nROOT root\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Xrotation Yrotation\n JOINT Hips\n {\n  OFFSET 0 93.9 -3\n  CHANNELS 6 Xposition "
      "Yposition Zposition Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n "
      "}\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n0 0 0 0 0 0 -4.5 86.5 -1.5 0 0 0\n";
  auto r = parse_bvh(text, "six.bvh");
  REQUIRE_MESSAGE(r.ok(), r.error().message);
  check_vec(r->skeleton.rest_pose()[1].translation, {0, 93.9f, -3});
  check_vec(r->clips[0].frame(0)[1].translation, {-4.5f, 86.5f, -1.5f});
}

TEST_CASE("bvh: tabs and CRLF parse the same and keep line numbers") {
  std::string crlf = replace_all(replace_all(kSimple, "  ", "\t"), "\n", "\r\n");
  auto a = parse_bvh(kSimple, "a.bvh");
  auto b = parse_bvh(crlf, "a.bvh");
  REQUIRE(a.ok());
  REQUIRE_MESSAGE(b.ok(), b.error().message);
  REQUIRE(a->clips[0].frames().size() == b->clips[0].frames().size());
  for (size_t i = 0; i < a->clips[0].frames().size(); ++i) {
    CHECK(a->clips[0].frames()[i].translation == b->clips[0].frames()[i].translation);
    CHECK(a->clips[0].frames()[i].rotation == b->clips[0].frames()[i].rotation);
  }
  // Line 25 (the last motion line) loses a value: the error names line 25 in both.
  std::string bad = replace_all(crlf, "4 5 6 90 0 0 0 90 0 0 0 0", "4 5 6 90 0 0 0 90 0 0 0");
  CHECK(error_of(bad) == "t.bvh:25: motion frame 2 has 11 values, expected 12 (one per channel)");
  // Old Mac line ends (lone CR) count as lines too.
  std::string cr = replace_all(kSimple, "\n", "\r");
  auto c = parse_bvh(cr, "a.bvh");
  REQUIRE_MESSAGE(c.ok(), c.error().message);
  CHECK(c->clips[0].frame_count() == 2);
}

TEST_CASE("bvh: frame-count mismatches") {
  SUBCASE("more motion lines than declared: all imported, with a warning") {
    std::string text = replace_all(kSimple, "Frames: 2", "Frames: 1");
    auto r = parse_bvh(text, "file.bvh");
    REQUIRE(r.ok());
    CHECK(r->clips[0].frame_count() == 2);
    REQUIRE(r->warnings.size() == 1);
    CHECK(r->warnings[0] ==
          "file.bvh:22: header says Frames: 1 but 2 motion lines follow; imported all 2");
  }
  SUBCASE("fewer motion lines than declared: error naming the line where the frame is missing") {
    std::string text = replace_all(kSimple, "Frames: 2", "Frames: 3");
    CHECK(error_of(text, "file.bvh") ==
          "file.bvh:26: expected motion frame 3 but the file ends; header says Frames: 3 (line 22) "
          "but only 2 motion lines follow");
  }
  SUBCASE("trailing blank lines are not frames") {
    auto r = parse_bvh(std::string(kSimple) + "\n\n   \n", "f.bvh");
    REQUIRE(r.ok());
    CHECK(r->clips[0].frame_count() == 2);
    CHECK(r->warnings.empty());
  }
  SUBCASE("no frames: skeleton only") {
    std::string text = std::string(kSimple).substr(0, std::string(kSimple).find("Frames"));
    text += "Frames: 0\nFrame Time: 0.01\n";
    auto r = parse_bvh(text, "f.bvh");
    REQUIRE(r.ok());
    CHECK(r->skeleton.joint_count() == 3);
    CHECK(r->clips.empty());
    REQUIRE(r->warnings.size() == 1);
    CHECK(r->warnings[0] == "f.bvh:22: no motion frames; imported the skeleton only");
  }
}

TEST_CASE("bvh: malformed input gives one line-numbered error") {
  const std::string s = kSimple;
  struct Case {
    std::string text;
    std::string message;
  };
  const Case cases[] = {
      {"", "t.bvh:1: expected HIERARCHY but found an empty file"},
      {"HIERARCHY\n", "t.bvh:2: file ends before ROOT"},
      {replace_all(s, "CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT",
                   "CHANNELS 3 Zrotation Xrotation Wrotation\n    JOINT"),
       "t.bvh:9: expected a channel name (Xposition ... Zrotation) but found 'Wrotation'"},
      {replace_all(s, "CHANNELS 6 X", "CHANNELS 7 X"),
       "t.bvh:5: CHANNELS count must be 0 to 6, found '7'"},
      {replace_all(s, "OFFSET 0 10 0", "OFFSET 0 ten 0"),
       "t.bvh:8: OFFSET needs 3 numbers; value 2 is 'ten'"},
      {replace_all(s, "  JOINT Spine\n  {", "  JOINT Spine\n  ["),
       "t.bvh:7: expected '{' but found '['"},
      {replace_all(s, "Frame Time: 0.0333333", "Frame Time: 0"),
       "t.bvh:23: Frame Time: must be a number of seconds in [0.001, 3600], found '0'"},
      {replace_all(s, "Frames: 2", "Frames: -1"),
       "t.bvh:22: Frames: needs a non-negative whole number, found '-1'"},
      {replace_all(s, "Frames: 2", "Frames: 99999999999"),
       "t.bvh:22: Frames: 99999999999 is more than the limit of 1048576"},
      {replace_all(s, "1 2 3 0 0 0", "1 2 x 0 0 0"),
       "t.bvh:24: motion frame 1: value 3 'x' is not a finite number"},
      {replace_all(s, "1 2 3 0 0 0", "1 2 nan 0 0 0"),
       "t.bvh:24: motion frame 1: value 3 'nan' is not a finite number"},
      {replace_all(s, "4 5 6 90", "4 5 6 90 1"),
       "t.bvh:25: motion frame 2 has 13 values, expected 12 (one per channel)"},
      {replace_all(s, "MOTION", "MOTON"),
       "t.bvh:21: expected MOTION after the hierarchy but found 'MOTON'"},
      {replace_all(s, "    OFFSET 0 10 0\n", ""), "t.bvh:18: joint 'Spine' (line 6) has no OFFSET"},
      {replace_all(s, "MOTION\n", "ROOT Other\n{\nOFFSET 0 0 0\n}\nMOTION\n"),
       "t.bvh:21: a second ROOT: files with several skeletons are not supported"},
      {replace_all(s, "      End Site\n", "      JOINT\n"), "t.bvh:14: JOINT needs a joint name"},
      {replace_all(s, "        OFFSET 0 2 0\n", "        JOINT X\n"),
       "t.bvh:16: JOINT inside an End Site block"},
      {s.substr(0, s.find("MOTION")), "t.bvh:21: file ends before MOTION"},
      {s.substr(0, s.find("    }\n  }\n}")),
       "t.bvh:18: file ends inside the block opened at line 10"},
      {replace_all(s, "CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT",
                   "CHANNELS 3 Zrotation Zrotation Yrotation\n    JOINT"),
       "t.bvh:9: channel 'Zrotation' listed twice"},
      {replace_all(s, "}\nMOTION", "}\n}\nMOTION"),
       "t.bvh:21: expected MOTION after the hierarchy but found '}'"},
      {replace_all(s, "Frame Time:", "FrameTime:"),
       "t.bvh:23: expected 'Frame Time:' but found 'FrameTime:'"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.text);
    const std::string msg = error_of(c.text);
    CHECK(msg == c.message);
    CHECK(msg.find('\n') == std::string::npos);
  }
}

TEST_CASE("bvh: every truncation is a line-numbered error or a complete prefix") {
  const std::string s = kSimple;
  const size_t last_line = s.rfind("4 5 6");
  const std::regex form(R"(t\.bvh:(\d+): .+)");
  for (size_t n = 0; n < s.size(); ++n) {
    CAPTURE(n);
    auto r = parse_bvh(s.substr(0, n), "t.bvh");
    if (r.ok()) {
      // Only a cut inside the final line's last number can still parse (as a shorter number).
      CHECK(n > last_line + std::string("4 5 6 90 0 0 0 90 0 0 0").size());
      continue;
    }
    std::smatch m;
    const std::string msg = r.error().message;
    REQUIRE_MESSAGE(std::regex_match(msg, m, form), msg);
    const int line = std::stoi(m[1]);
    const int lines_in_prefix = 1 + static_cast<int>(std::count(s.begin(), s.begin() + n, '\n'));
    CHECK(line >= 1);
    CHECK(line <= lines_in_prefix + 1);
  }
}

TEST_CASE("bvh: duplicate joint names are made unique with a warning") {
  const std::string text =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n JOINT B\n "
      "{\n  "
      "OFFSET 1 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n }\n JOINT B\n {\n  OFFSET -1 0 "
      "0\n  "
      "CHANNELS 3 Zrotation Xrotation Yrotation\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 "
      "0 0 0 0 0 0\n";
  auto r = parse_bvh(text, "dup.bvh");
  REQUIRE_MESSAGE(r.ok(), r.error().message);
  CHECK(r->skeleton.names()[1] == "B");
  CHECK(r->skeleton.names()[2] == "B_2");
  REQUIRE(r->warnings.size() == 1);
  CHECK(r->warnings[0] == "dup.bvh:11: joint name 'B' repeats (first at line 6); renamed to 'B_2'");
}

TEST_CASE("bvh: names with spaces, braces on the name line, keywords in any case") {
  const std::string text =
      "hierarchy\nroot Left Hip {\n offset 0 0 0\n channels 1 yrotation\n end site {\n offset 0 1 "
      "0\n }\n}\n"
      "motion\nFrames : 1\nFrame Time : 0.5\n45\n";
  auto r = parse_bvh(text, "x.bvh");
  REQUIRE_MESSAGE(r.ok(), r.error().message);
  CHECK(r->skeleton.names()[0] == "Left Hip");
  CHECK(r->clips[0].sample_rate() == 2.0f);
}

TEST_CASE("bvh: unit scale multiplies offsets and translations, not rotations") {
  bake::BvhOptions o;
  o.unit_scale = 0.01f;
  auto r = parse_bvh(kSimple, "s.bvh", o);
  REQUIRE(r.ok());
  check_vec(r->skeleton.rest_pose()[1].translation, {0, 0.1f, 0}, 1e-7f);
  check_vec(r->clips[0].frame(1)[0].translation, {0.04f, 0.05f, 0.06f}, 1e-7f);
  auto plain = parse_bvh(kSimple, "s.bvh");
  CHECK(r->clips[0].frame(1)[1].rotation == plain->clips[0].frame(1)[1].rotation);
  o.unit_scale = 0.0f;
  CHECK_FALSE(parse_bvh(kSimple, "s.bvh", o).ok());
}

TEST_CASE("bvh: deep nesting is fine, more than kMaxJoints joints is an error") {
  auto chain = [](int joints) {
    std::string t = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n";
    for (int i = 1; i < joints; ++i) t += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n";
    for (int i = 1; i < joints; ++i) t += "}\n";
    t += "}\nMOTION\nFrames: 1\nFrame Time: 0.01\n5\n";
    return t;
  };
  auto ok = parse_bvh(chain(Skeleton::kMaxJoints), "deep.bvh");
  REQUIRE_MESSAGE(ok.ok(), ok.error().message);
  CHECK(ok->skeleton.joint_count() == Skeleton::kMaxJoints);
  CHECK(ok->skeleton.parents()[Skeleton::kMaxJoints - 1] == Skeleton::kMaxJoints - 2);
  const std::string msg = error_of(chain(Skeleton::kMaxJoints + 1));
  CHECK(msg.find("more than 1024 joints") != std::string::npos);
  CHECK(msg.rfind("t.bvh:", 0) == 0);
}

TEST_CASE("bvh: file size limit and missing files") {
  bake::BvhOptions o;
  o.max_file_bytes = 100;
  CHECK_FALSE(parse_bvh(kSimple, "big.bvh", o).ok());
  auto r = bake::import_bvh("/nonexistent/x.bvh");
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.rfind("/nonexistent/x.bvh: cannot open", 0) == 0);
}
