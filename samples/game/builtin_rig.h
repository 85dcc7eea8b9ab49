// A procedural test character (skeleton and simple clips for every locomotion role), used with
// --builtin: lets the renderer and the frame loop run without any pack, e.g. before the content
// build has produced one. It is a test rig, not content: motions are sine-wave approximations.
#pragma once

#include "anima/character/character_model.h"
#include "anima/core/result.h"

namespace game {

anima::Result<anima::CharacterModel> make_builtin_model();

}  // namespace game
