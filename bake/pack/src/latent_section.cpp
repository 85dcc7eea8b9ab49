// LATM v1 encoder (anima/bake/latent_section.h): the exact inverse of
// anima::latent::decode_latent_model.
#include "anima/bake/latent_section.h"

#include "anima/bake/payload_writer.h"
#include "anima/latent/pose_vector.h"

namespace anima::bake {

std::vector<std::byte> encode_latent_model(const anima::latent::LatentModelDesc& d) {
  PayloadWriter w;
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
  w.u64(0);  // reserved
  w.string(d.skeleton);
  w.align();
  const auto f64s = [&w](const std::vector<double>& v) {
    w.f64s(v);
    w.align();
  };
  const auto i32s = [&w](const std::vector<int32_t>& v) {
    w.i32s(v);
    w.align();
  };
  f64s(d.x);
  f64s(d.pose_mean);
  i32s(d.pose_channels);
  f64s(d.pose_scale);
  f64s(d.pose_weights);
  f64s(d.pose_kinv);
  i32s(d.velocity_frames);
  i32s(d.velocity_channels);
  f64s(d.velocity_scale);
  f64s(d.velocity_weights);
  f64s(d.velocity_kinv);
  i32s(d.dynamics_frames);
  f64s(d.dynamics_weights);
  f64s(d.dynamics_kinv);
  for (const anima::latent::LatentClipRange& c : d.clips) {
    w.string(c.name);
    w.u32(static_cast<uint32_t>(c.start));
    w.u32(static_cast<uint32_t>(c.count));
    w.u32(c.mirrored ? 1u : 0u);
  }
  w.align();
  f64s(d.sparse_points);
  f64s(d.sparse_weights);
  f64s(d.sparse_vinv);
  return w.take();
}

Result<void> add_latent_model(PackWriter& writer, std::string name,
                              const anima::latent::LatentModelDesc& desc) {
  const std::string who = "pack writer: latent model '" + name + "'";
  if (auto ok = check_payload_string(desc.skeleton, who + ": skeleton name"); !ok) return ok;
  for (const anima::latent::LatentClipRange& c : desc.clips) {
    if (auto ok = check_payload_string(c.name, who + ": clip name"); !ok) return ok;
  }
  if (auto model = anima::latent::LatentModel::create(desc); !model) {
    return make_error(who + ": " + model.error().message);
  }
  return writer.add_section(anima::latent::kSectionLatentModel,
                            anima::latent::kLatentModelSectionVersion, std::move(name),
                            encode_latent_model(desc));
}

}  // namespace anima::bake
