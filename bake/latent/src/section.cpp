// LATM v1 encoder: the exact inverse of anima::latent::decode_latent_model.
#include <bit>
#include <cstring>

#include "anima/bake/latent/embed.h"
#include "anima/bake/pack_writer.h"
#include "anima/latent/pose_vector.h"

namespace anima::bake::latent {

namespace {

class Writer {
 public:
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes.push_back(std::byte((v >> (8 * i)) & 0xff));
  }
  void f32(float v) { u32(std::bit_cast<uint32_t>(v)); }
  void f64(double v) {
    const uint64_t b = std::bit_cast<uint64_t>(v);
    for (int i = 0; i < 8; ++i) bytes.push_back(std::byte((b >> (8 * i)) & 0xff));
  }
  void string(const std::string& s) {
    u32(static_cast<uint32_t>(s.size()));
    for (char c : s) bytes.push_back(std::byte(static_cast<unsigned char>(c)));
  }
  void align() {
    while (bytes.size() % 16 != 0) bytes.push_back(std::byte{0});
  }
  void doubles(const std::vector<double>& v) {
    for (double x : v) f64(x);
    align();
  }
  void ints(const std::vector<int32_t>& v) {
    for (int32_t x : v) u32(static_cast<uint32_t>(x));
    align();
  }
  std::vector<std::byte> bytes;
};

}  // namespace

std::vector<std::byte> encode_latent_model(const anima::latent::LatentModelDesc& d) {
  Writer w;
  const uint32_t q = static_cast<uint32_t>(d.latent_dim);
  const uint32_t sm = q ? static_cast<uint32_t>(d.sparse_points.size() / q) : 0;
  const uint32_t header[12] = {
      static_cast<uint32_t>(d.joint_count),
      q,
      static_cast<uint32_t>(d.frame_count()),
      static_cast<uint32_t>(d.pose_mean.size()),
      static_cast<uint32_t>(d.pose_channels.size()),
      static_cast<uint32_t>(anima::latent::velocity_vector_size(d.joint_count)),
      static_cast<uint32_t>(d.velocity_channels.size()),
      static_cast<uint32_t>(d.velocity_frames.size()),
      static_cast<uint32_t>(d.dynamics_frames.size()),
      static_cast<uint32_t>(d.dynamics_input),
      static_cast<uint32_t>(d.clips.size()),
      sm};
  for (uint32_t h : header) w.u32(h);
  w.f32(d.sample_rate);
  for (int i = 0; i < 3; ++i) w.u32(0);
  for (double a : d.alpha) w.f64(a);
  for (double b : d.beta) w.f64(b);
  for (double g : d.gamma) w.f64(g);
  w.f64(d.mu_sigma);
  w.f64(0.0);
  w.string(d.skeleton);
  w.align();
  w.doubles(d.x);
  w.doubles(d.pose_mean);
  w.ints(d.pose_channels);
  w.doubles(d.pose_scale);
  w.doubles(d.pose_weights);
  w.doubles(d.pose_kinv);
  w.ints(d.velocity_frames);
  w.ints(d.velocity_channels);
  w.doubles(d.velocity_scale);
  w.doubles(d.velocity_weights);
  w.doubles(d.velocity_kinv);
  w.ints(d.dynamics_frames);
  w.doubles(d.dynamics_weights);
  w.doubles(d.dynamics_kinv);
  for (const auto& c : d.clips) {
    w.string(c.name);
    w.u32(static_cast<uint32_t>(c.start));
    w.u32(static_cast<uint32_t>(c.count));
    w.u32(c.mirrored ? 1u : 0u);
  }
  w.align();
  w.doubles(d.sparse_points);
  w.doubles(d.sparse_weights);
  w.doubles(d.sparse_vinv);
  return std::move(w.bytes);
}

Result<void> add_latent_model(PackWriter& writer, std::string name,
                              const anima::latent::LatentModelDesc& desc) {
  return writer.add_section(anima::latent::kSectionLatentModel,
                            anima::latent::kLatentModelSectionVersion, std::move(name),
                            encode_latent_model(desc));
}

}  // namespace anima::bake::latent
