// LATM: anima::bake::latent's encoder entry points forward to the one LATM encoder in bake/pack
// (anima/bake/latent_section.h), which writes through the shared PayloadWriter.
#include "anima/bake/latent/embed.h"
#include "anima/bake/latent_section.h"

namespace anima::bake::latent {

std::vector<std::byte> encode_latent_model(const anima::latent::LatentModelDesc& desc) {
  return anima::bake::encode_latent_model(desc);
}

Result<void> add_latent_model(PackWriter& writer, std::string name,
                              const anima::latent::LatentModelDesc& desc) {
  return anima::bake::add_latent_model(writer, std::move(name), desc);
}

}  // namespace anima::bake::latent
