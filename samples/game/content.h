// Content: the characters the game can show, loaded from packs (or the built-in test rig).
//
// A pack contributes one character per SKEL section that has a CLIP set: the model, a skinned
// mesh (its MESH section when bound to that skeleton, else a generated bone-capsule body) and,
// the latent models the pack carries, for the HUD's latent view. A model pack (SKEL + LATM, no
// clips, as `anima-bake embed` writes) adds its latent models to the character of the same
// skeleton name, whichever order the packs load in (finish_content); a character may have
// several (the default content has `walk` and `strikes`). Pack errors are returned as
// one line "PATH: <reader message>". Loading happens once at start-up.
//
// Locomotion (locomotion.h): a model pack's PLCY sections (`anima-bake policy`, e.g. the default
// content's walk_policy.anpk, run_policy, punch_policy, kick_policy) become latent controllers
// of the character their model fits; an MTCH section in any loaded pack (`anima-bake match-db`)
// becomes its motion-matching database, and a character with idle/walk/run roles but no MTCH section gets one built at load from those
// clips (the clips `anima-bake match-db` indexes by default). What is missing is reported in one
// line each by finish_content and leaves that method unavailable (clip selection always is).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "anima/character/character_model.h"
#include "anima/control/policy.h"
#include "anima/core/result.h"
#include "anima/matching/database.h"
#include "latent_view.h"
#include "locomotion.h"
#include "renderer.h"

namespace game {

struct CharacterAsset {
  std::string source;                            // pack path, or "builtin"
  std::unique_ptr<anima::CharacterModel> model;  // heap: characters keep its address
  MeshData mesh;
  std::vector<glm::mat4> inverse_bind;
  bool generated_mesh = false;
  bool has_vertex_colors = false;
  // The latent models trained on this character (none: no latent view). The HUD shows the one
  // trained on the clip on show (`latent_shown`, kept while the clip is in none of them).
  std::vector<std::unique_ptr<LatentView>> latents;
  int latent_shown = 0;
  // Latent controllers (heading and strike policies) bound to their models, by PLCY section name.
  struct Controller {
    std::string name, source;  // PLCY section, pack path
    std::unique_ptr<anima::latent::LatentModel> model;
    std::unique_ptr<anima::control::Policy> policy;
    int view = -1;  // latents[] index of the same model (the latent panel), -1: none
  };
  std::vector<Controller> controllers;
  std::unique_ptr<anima::matching::MatchDatabase> matching;
  std::string matching_source;  // "PATH: MTCH 'name'" or "built at load from N clips"
  // The pieces the locomotion methods use: the walk and run policies (by name: the heading
  // policy named "walk..." or the first, "run..."), the punch and kick policies (strike
  // policies: "kick..." the kick, the first other one the punch), the matching database.
  LocomotionAssets locomotion() const;
  // Levels of detail: the mesh, and clustered copies (kLodCells) for characters further away
  // than kLodDistances (metres for a 1.8 m character; scaled by its height).
  static constexpr int kLods = 4;
  static constexpr float kLodCells[kLods - 1] = {0.025f, 0.045f, 0.1f};
  static constexpr float kLodDistances[kLods - 1] = {3.0f, 6.0f, 12.0f};
  MeshData lods[kLods - 1];
  uint32_t gpu_mesh[kLods] = {};
  uint32_t triangles[kLods] = {};
  // Bounding height of the rest pose, for the camera and the viewer.
  float height = 1.8f;
};

struct Content {
  std::vector<CharacterAsset> characters;
  // Model packs waiting for their character (path, bytes).
  std::vector<std::pair<std::string, std::vector<std::byte>>> latent_packs;
  // MTCH sections found in the loaded packs (source, database), attached by finish_content.
  std::vector<std::pair<std::string, anima::matching::MatchDatabase>> match_databases;
  // Index of the character named `name`, else of the first one whose model has a walk clip, else 0.
  int pick(const std::string& name) const;
};

// Appends the characters of one pack.
anima::Result<void> load_pack(const std::string& path, Content& content);
anima::Result<void> add_builtin(Content& content);
// Attaches the latent models and policies of model packs (fails when one matches no loaded
// character) and the matching databases (building one where none was loaded). Appends one line
// per character and locomotion method that is unavailable to `notes` (why, and what is used).
anima::Result<void> finish_content(Content& content, std::vector<std::string>* notes = nullptr);
// *.anpk files in `dir`, sorted; empty when the folder does not exist.
std::vector<std::string> list_packs(const std::string& dir);

}  // namespace game
