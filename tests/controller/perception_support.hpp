// Building perceptions by hand for the controller tests.
#pragma once

#include "endoswarm/controller/controller.hpp"

namespace endoswarm::controller::test {

/// `p` with one more camera blob of `kind` at `bearing_rad` and `distance_m`.
inline Perception with_blob(Perception p, BlobKind kind, double bearing_rad, double distance_m) {
  p.blobs[p.blob_count++] = {kind, bearing_rad, distance_m};
  return p;
}

}  // namespace endoswarm::controller::test
