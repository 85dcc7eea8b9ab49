// Typed decoders on hostile payloads: counts that overflow or cannot fit, strings that run off
// the end, NaN floats, indices out of range. Each gives a clean error naming the section, the
// field and (where it applies) the payload byte offset, and nothing huge is ever allocated.
// Payloads are valid encoder output patched at the offsets docs/pack-format.md specifies.
#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <limits>

#include "anima/bake/pack_writer.h"
#include "anima/core/pack.h"
#include "sample_content.h"

namespace anima::test {
namespace {

using Bytes = std::vector<std::byte>;

void put32(Bytes& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + size_t(i)] = std::byte(uint8_t(v >> (8 * i)));
}
void put16(Bytes& b, size_t at, uint16_t v) {
  b[at] = std::byte(uint8_t(v));
  b[at + 1] = std::byte(uint8_t(v >> 8));
}
void putf(Bytes& b, size_t at, float v) { put32(b, at, std::bit_cast<uint32_t>(v)); }
uint32_t get32(const Bytes& b, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(b[at + size_t(i)]) << (8 * i);
  return v;
}

PackSection section(uint32_t tag, const Bytes& payload) {
  PackSection s;
  s.tag = tag;
  s.version = 1;
  s.name = tag == kSectionSkeleton ? "mannequin" : tag == kSectionClipSet ? "moves" : "body";
  s.data = payload;
  return s;
}

// The decoder's error for `payload`, or "" when it decodes.
std::string decode_error(uint32_t tag, const Bytes& payload) {
  const PackSection s = section(tag, payload);
  if (tag == kSectionSkeleton) {
    auto r = decode_skeleton(s);
    return r.ok() ? "" : r.error().message;
  }
  if (tag == kSectionClipSet) {
    auto r = decode_clip_set(s);
    return r.ok() ? "" : r.error().message;
  }
  auto r = decode_mesh(s);
  return r.ok() ? "" : r.error().message;
}

const float kNaN = std::numeric_limits<float>::quiet_NaN();

// Layout facts of the sample payloads (docs/pack-format.md), checked before they are relied on.
constexpr size_t kSkelParents = 16, kSkelMirror = 32, kSkelRest = 48, kSkelNames = 328;
constexpr size_t kClip0 = 48, kClip0Frames = 80, kClip0Root = 1488, kClip1 = 1552;
constexpr size_t kMeshPositions = 48, kMeshColors = 208, kMeshJoints = 288, kMeshWeights = 336,
                 kMeshIndices = 432;

}  // namespace

TEST_CASE("hostile payloads: the sample payloads have the documented layout") {
  const Bytes skel = bake::encode_skeleton(sample_skeleton());
  CHECK(skel.size() == 400);
  CHECK(get32(skel, 0) == 7);
  CHECK(get32(skel, kSkelParents) == 0x0000FFFFu);  // parents -1, 0
  CHECK(get32(skel, kSkelNames) == 4);              // "hips"
  const Bytes clip = bake::encode_clip_set(sample_clip_set());
  CHECK(get32(clip, kClip0 + 4) == 5);
  CHECK(get32(clip, kClip0 + 8) == 7);
  CHECK(get32(clip, kClip0 + 12) == 2);  // root motion, not looping
  CHECK(get32(clip, kClip1 + 4) == 4);
  CHECK(get32(clip, kClip1 + 12) == 1);  // looping
  const Bytes mesh = bake::encode_mesh(sample_mesh());
  CHECK(mesh.size() == 928);
  CHECK(get32(mesh, kMeshIndices + 4) == 1);
  for (uint32_t tag : {kSectionSkeleton, kSectionClipSet, kSectionMesh}) {
    const Bytes& b = tag == kSectionSkeleton ? skel : tag == kSectionClipSet ? clip : mesh;
    CHECK(decode_error(tag, b) == "");
  }
}

TEST_CASE("hostile payloads: skeleton") {
  const Bytes good = bake::encode_skeleton(sample_skeleton());
  Bytes b = good;
  put32(b, 0, 0);
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': joint count 0 at payload byte 0 is outside [1, 1024]");
  b = good;
  put32(b, 0, 0x80000000u);
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': joint count 2147483648 at payload byte 0 is outside [1, 1024]");
  b = good;
  put32(b, 0, 1000);
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': parent indices needs 2000 bytes at payload byte 16 but only 384 "
        "remain (payload is 400 bytes)");
  b = good;
  put32(b, 8, 5);
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': reserved field at payload byte 8 is 5 (expected 0)");
  b = good;
  put16(b, kSkelParents + 2 * 4, 77);
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': joint 4 parent 77 is out of range for 7 joints");
  b = good;
  put16(b, kSkelParents + 2 * 2, uint16_t(-9));
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': joint 2 parent -9 is out of range for 7 joints");
  b = good;
  put16(b, kSkelParents + 2 * 1, 1);  // its own parent
  CHECK(decode_error(kSectionSkeleton, b)
            .find("section SKEL 'mannequin': joint 1 'spine' has parent 1") == 0);
  b = good;
  put16(b, kSkelMirror + 2 * 6, 700);
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': mirror map entry 6 is out of range");
  b = good;
  put16(b, kSkelMirror + 2 * 3, 3);  // LeftArm no longer pairs back with RightArm
  CHECK(decode_error(kSectionSkeleton, b).find("section SKEL 'mannequin': mirror map pairs") == 0);
  b = good;
  putf(b, kSkelRest + 40 * 2 + 4, kNaN);
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': joint 'head' rest transform is not finite");
  b = good;
  putf(b, kSkelRest + 40 * 2 + 24, 2.0f);  // qw of head
  CHECK(decode_error(kSectionSkeleton, b).find("rest rotation is not a unit quaternion") !=
        std::string::npos);
  b = good;
  put32(b, kSkelNames, 0xFFFFFFFFu);
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': joint 0 name at payload byte 328 claims 4294967295 bytes (at "
        "most 255)");
  b = good;
  put32(b, kSkelNames, 200);
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': joint 0 name needs 200 bytes at payload byte 332 but only 68 "
        "remain (payload is 400 bytes)");
  b = good;
  b[kSkelNames + 5] = std::byte{0};  // "h\0ps"
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': joint 0 name at payload byte 328 contains a NUL byte");
  b = good;
  put32(b, kSkelNames, 0);  // empty name; the names after it shift and no longer line up
  CHECK(decode_error(kSectionSkeleton, b) != "");
  b = good;
  for (size_t k = 0; k < 4; ++k) b[349 + k] = std::byte("hips"[k]);  // "head" -> "hips"
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': joint name 'hips' is used by joints 0 and 2");
  b = good;
  b[399] = std::byte{1};  // alignment padding after the names
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': padding byte at payload byte 399 is not zero");
  b = good;
  b.resize(416);
  CHECK(decode_error(kSectionSkeleton, b) ==
        "section SKEL 'mannequin': 16 unexpected bytes after the last field at payload byte 400");
}

TEST_CASE("hostile payloads: clip set") {
  const Bytes good = bake::encode_clip_set(sample_clip_set());
  Bytes b = good;
  put32(b, 0, 0x80000000u);
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip count 2147483648 cannot fit in the " +
            std::to_string(good.size() - 48) + " bytes after payload byte 48");
  b = good;
  put32(b, 0, 4);  // one clip more than there is
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip 3 sample rate needs 4 bytes at payload byte " +
            std::to_string(good.size()) + " but only 0 remain (payload is " +
            std::to_string(good.size()) + " bytes)");
  b = good;
  put32(b, 0, 2);
  CHECK(decode_error(kSectionClipSet, b).find("unexpected bytes after the last field") !=
        std::string::npos);
  b = good;
  put32(b, kClip0 + 4, 0x80000000u);
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip 0 'walk': frame count 2147483648 at payload byte 52 is "
        "outside [1, 1048576]");
  b = good;
  put32(b, kClip0 + 4, 1 << 20);  // the largest legal count, in a 4 KB payload
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip 0 'walk' frames needs 293601280 bytes at payload byte 80 but "
        "only " +
            std::to_string(good.size() - 80) + " remain (payload is " +
            std::to_string(good.size()) + " bytes)");
  b = good;
  put32(b, kClip0 + 8, 0);
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip 0 'walk': joint count 0 at payload byte 56 is outside [1, "
        "1024]");
  b = good;
  put32(b, kClip1 + 8, 6);
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip 1 'idle' has 6 joints but clip 0 has 7");
  b = good;
  put32(b, kClip0 + 12, 6);
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip 0 'walk': unknown flags 6 at payload byte 60");
  b = good;
  putf(b, kClip0, kNaN);
  CHECK(decode_error(kSectionClipSet, b).find("section CLIP 'moves': clip 'walk': sample rate") ==
        0);
  b = good;
  putf(b, kClip1, 6.9e-41f);  // denormal: in range, but 4 frames would last forever
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip 'idle': sample rate is so small that 4 frames last longer "
        "than a float can hold");
  b = good;
  putf(b, kClip0, -30.0f);
  CHECK(decode_error(kSectionClipSet, b).find("Hz is outside (0, 1000]") != std::string::npos);
  b = good;
  putf(b, kClip0Frames + 40 * 9 + 8, kNaN);  // frame 1, joint 2, translation z
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip 'walk': frame 1 joint 2 has a non-finite value or a non-unit "
        "rotation");
  b = good;
  putf(b, kClip0Frames + 12, 0.5f);  // frame 0 joint 0 qx: no longer unit
  CHECK(decode_error(kSectionClipSet, b).find("frame 0 joint 0 has a non-finite value") !=
        std::string::npos);
  b = good;
  putf(b, kClip0Root + 12 * 3 + 8, std::numeric_limits<float>::infinity());
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip 'walk': root track has a non-finite sample");
  b = good;
  b[20] = std::byte{'n'};  // the set name in the payload no longer matches the section's
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip set name 'noves' differs from the section name");
  b = good;
  put32(b, 25, 0x7FFFFFFF);  // skeleton name length
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': skeleton name at payload byte 25 claims 2147483647 bytes (at most "
        "255)");
  b = good;
  put32(b, kClip0 + 16, 100000);  // clip name length
  CHECK(decode_error(kSectionClipSet, b) ==
        "section CLIP 'moves': clip 0 name at payload byte 64 claims 100000 bytes (at most 255)");
}

TEST_CASE("hostile payloads: mesh") {
  const Bytes good = bake::encode_mesh(sample_mesh());
  Bytes b = good;
  put32(b, 0, 0xFFFFFFFFu);
  // 60 bytes per coloured vertex, 4 per index, 64 per inverse bind.
  CHECK(decode_error(kSectionMesh, b) ==
        "section MESH 'body': 4294967295 vertices, 12 indices and 7 inverse binds needs " +
            std::to_string(4294967295ull * 60 + 12 * 4 + 7 * 64) +
            " bytes at payload byte 48 but only 880 remain (payload is 928 bytes)");
  b = good;
  put32(b, 4, 0x40000000u);
  CHECK(decode_error(kSectionMesh, b)
            .find("needs " + std::to_string(6 * 60 + (1ull << 30) * 4 + 7 * 64) + " bytes") !=
        std::string::npos);
  b = good;
  put32(b, 8, 0);
  CHECK(decode_error(kSectionMesh, b) ==
        "section MESH 'body': joint count 0 at payload byte 8 is outside [1, 1024]");
  b = good;
  put32(b, 12, 3);
  CHECK(decode_error(kSectionMesh, b) == "section MESH 'body': unknown flags 3 at payload byte 12");
  b = good;
  put32(b, kMeshIndices + 4 * 7, 6);
  CHECK(decode_error(kSectionMesh, b) ==
        "section MESH 'body': mesh 'body': index 7 = 6 is out of range (6 vertices)");
  b = good;
  put16(b, kMeshJoints + 8 * 2 + 2, 7);
  CHECK(decode_error(kSectionMesh, b) ==
        "section MESH 'body': mesh 'body': vertex 2 references joint 7 of 7");
  b = good;
  putf(b, kMeshPositions + 12 * 3 + 4, kNaN);
  CHECK(decode_error(kSectionMesh, b) ==
        "section MESH 'body': mesh 'body': vertex 3 is not finite");
  b = good;
  putf(b, kMeshColors + 12 * 1, kNaN);
  CHECK(decode_error(kSectionMesh, b) ==
        "section MESH 'body': mesh 'body': a vertex colour is not finite");
  b = good;
  putf(b, kMeshWeights + 16 * 4, 0.25f);
  CHECK(decode_error(kSectionMesh, b).find("vertex 4 weights sum to") != std::string::npos);
  b = good;
  putf(b, kMeshWeights + 16 * 4 + 4, -0.5f);
  CHECK(decode_error(kSectionMesh, b) ==
        "section MESH 'body': mesh 'body': vertex 4 has an invalid weight");
  b = good;
  putf(b, 928 - 4, kNaN);
  CHECK(
      decode_error(kSectionMesh, b).find("section MESH 'body': mesh 'body': inverse bind matrix") ==
      0);
  b = good;
  put32(b, 4, 13);  // not a triangle list; the payload is then 4 bytes short
  CHECK(decode_error(kSectionMesh, b) != "");
}

TEST_CASE("hostile payloads: every truncation of every payload is refused, no flip crashes") {
  const Bytes payloads[] = {bake::encode_skeleton(sample_skeleton()),
                            bake::encode_clip_set(sample_clip_set()),
                            bake::encode_mesh(sample_mesh())};
  const uint32_t tags[] = {kSectionSkeleton, kSectionClipSet, kSectionMesh};
  for (int k = 0; k < 3; ++k) {
    const std::string label = "section " + fourcc_string(tags[k]) + " '";
    for (size_t n = 0; n < payloads[k].size(); ++n) {
      const Bytes cut(payloads[k].begin(), payloads[k].begin() + long(n));
      const std::string e = decode_error(tags[k], cut);
      REQUIRE_MESSAGE(e.rfind(label, 0) == 0, "truncated at " << n << ": '" << e << "'");
    }
    // Flips: must end in a clean error or a valid object (the sanitizer build checks the rest).
    size_t refused = 0;
    Bytes b = payloads[k];
    for (size_t at = 0; at < b.size(); ++at) {
      b[at] ^= std::byte(uint8_t(1u << (at % 8)));
      refused += decode_error(tags[k], b) != "";
      b[at] = payloads[k][at];
    }
    CHECK(refused > 0);
  }
}

TEST_CASE("hostile payloads through a whole pack: readers name the section") {
  Bytes skel = bake::encode_skeleton(sample_skeleton());
  put16(skel, kSkelParents + 2 * 4, 77);
  bake::PackWriter w;
  REQUIRE(w.add_section(kSectionSkeleton, 1, "mannequin", skel).ok());
  REQUIRE(w.add_clip_set(sample_clip_set()).ok());
  // A mesh bound to a skeleton that lives in another pack: nothing to check it against here...
  MeshSection mesh = sample_mesh();
  mesh.skeleton = "elsewhere";
  REQUIRE(w.add_mesh("body", mesh).ok());
  const Bytes bytes = w.bytes();
  auto pack = Pack::open(bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto sk = read_skeleton(*pack);
  REQUIRE_FALSE(sk.ok());
  CHECK(sk.error().message ==
        "section SKEL 'mannequin': joint 4 parent 77 is out of range for 7 joints");
  CHECK(read_mesh(*pack).ok());

  // ...but clips or a mesh that disagree with a skeleton in the same pack are refused.
  bake::PackWriter w2;
  Skeleton small = sample_skeleton();
  {
    std::vector<std::string> names(small.names().begin(), small.names().end() - 1);
    std::vector<int16_t> parents(small.parents().begin(), small.parents().end() - 1);
    std::vector<Transform> rest(small.rest_pose().begin(), small.rest_pose().end() - 1);
    auto s = Skeleton::create(names, parents, rest);
    REQUIRE(s.ok());
    small = std::move(s).value();
  }
  REQUIRE(w2.add_skeleton("mannequin", small).ok());
  REQUIRE(w2.add_clip_set(sample_clip_set()).ok());
  REQUIRE(w2.add_mesh("body", sample_mesh()).ok());
  const Bytes bytes2 = w2.bytes();
  auto pack2 = Pack::open(bytes2);
  REQUIRE(pack2.ok());
  auto set = read_clip_set(*pack2);
  REQUIRE_FALSE(set.ok());
  CHECK(set.error().message ==
        "section CLIP 'moves': clips have 7 joints but skeleton 'mannequin' in this pack has 6");
  auto m = read_mesh(*pack2);
  REQUIRE_FALSE(m.ok());
  CHECK(m.error().message ==
        "section MESH 'body': 7 inverse binds but skeleton 'mannequin' in this pack has 6 joints");
}

}  // namespace anima::test
