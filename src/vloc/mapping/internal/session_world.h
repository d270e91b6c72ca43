#pragma once

// The true world of a rendered test-world session, which the mapping measurement tools
// (synth_map_accuracy.cc, map_diagnose.cc) compare maps against: the world `vloc synth` built
// for SYNTH_DIR's seed and the session's world variant.

#include <string>

#include "vloc/synth/session.h"
#include "vloc/synth/synth.h"
#include "vloc/synth/world.h"
#include "vloc/util/status.h"

namespace vloc::internal {

inline Result<synth::World> SessionWorld(const std::string& synth_dir, const std::string& session) {
  VLOC_ASSIGN_OR_RETURN(const synth::SynthManifest manifest, synth::ReadSynthManifest(synth_dir));
  VLOC_ASSIGN_OR_RETURN(const synth::SessionSpec spec, synth::MakeSessionSpec(session));
  return synth::World::Build({manifest.seed, spec.world_variant});
}

}  // namespace vloc::internal
