// The default content's humanoid and one of its policy packs (build/packs, baked by
// `anima-bake build content -o build/packs`), read once per process for the tests that run a
// controller through the ConstraintStage.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "anima/character/character_model.h"
#include "anima/control/policy.h"
#include "anima/core/pack.h"
#include "../../test_util.h"

namespace anima::test {

struct PolicyPacks {
  std::vector<std::byte> hbytes, pbytes;
  Pack hpack, ppack;
  std::optional<CharacterModel> character;
  control::PackPolicy policy;
};

// humanoid.anpk and `policy_pack` (e.g. "walk_policy.anpk"), or nullptr when either is not baked.
inline const PolicyPacks* policy_packs(const std::string& policy_pack) {
  static std::map<std::string, std::unique_ptr<PolicyPacks>> loaded;
  if (auto it = loaded.find(policy_pack); it != loaded.end()) return it->second.get();
  const std::filesystem::path dir = std::filesystem::path(bin_dir()) / ".." / "packs";
  auto h = read_file_bytes((dir / "humanoid.anpk").string());
  auto p = read_file_bytes((dir / policy_pack).string());
  std::unique_ptr<PolicyPacks> s;
  if (h && p) {
    s = std::make_unique<PolicyPacks>();
    s->hbytes = std::move(*h);
    s->pbytes = std::move(*p);
    s->hpack = Pack::open(s->hbytes).value();
    s->ppack = Pack::open(s->pbytes).value();
    s->character.emplace(CharacterModel::from_pack(s->hpack).value());
    s->policy = control::read_pack_policy(s->ppack).value();
  }
  return (loaded[policy_pack] = std::move(s)).get();
}

}  // namespace anima::test
