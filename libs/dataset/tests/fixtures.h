#pragma once
// Tiny trajectories for the dataset tests.
#include "vmpc/dataset/synth.h"

namespace vmpc::dataset::testing {

inline SynthOptions TinySynth(int cameras = 2) {
  SynthOptions o;
  o.seed = 3;
  o.num_cameras = cameras;
  o.image_height = 12;
  o.image_width = 16;
  o.square_size_px = 3;
  o.pixels_per_meter = 50;
  return o;
}

}  // namespace vmpc::dataset::testing
