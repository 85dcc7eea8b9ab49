// LATM v1 encoder: the exact inverse of anima::latent::decode_latent_model (layout in
// docs/latent-model.md, "LATM section"), written through the shared PayloadWriter. Lives with the
// other encoders so that every section is written by one writer; anima::bake::latent's
// encode_latent_model / add_latent_model (anima/bake/latent/embed.h) forward here.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "anima/bake/pack_writer.h"
#include "anima/core/result.h"
#include "anima/latent/model.h"

namespace anima::bake {

std::vector<std::byte> encode_latent_model(const anima::latent::LatentModelDesc& desc);
// Adds LATM section `name`; refuses a description LatentModel::create refuses (so nothing is
// written that the runtime would not load) and strings the payload reader would refuse.
Result<void> add_latent_model(PackWriter& writer, std::string name,
                              const anima::latent::LatentModelDesc& desc);

}  // namespace anima::bake
