// Placeholder; the pack writer is implemented with the pack format.
#include "anima/bake/pack_writer.h"
