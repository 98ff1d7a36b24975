// The artificial endocrine system (section 2.1): gland stimulation (eqs. 1, 6),
// hormone concentration (eq. 3) and the gland activation functions a_g(t).
#pragma once

#include <array>
#include <cstddef>

#include "endoswarm/controller/interface.hpp"
#include "endoswarm/controller/params.hpp"

namespace endoswarm::controller {

/// R_g(t): eq. 1 gives alpha * a; eq. 6 gives alpha * a / (1 + c_g(t-1)).
double gland_stimulation(const GlandParams& gland, double activation,
                         double previous_concentration) noexcept;

/// Eq. 3: c_g(t+1) = beta * c_g(t) + R_g(t+1). Never negative; NaN becomes 0.
double next_concentration(const GlandParams& gland, double concentration,
                          double activation) noexcept;

/// The fixed point of eq. 3 with eq. 6 for a constant activation: the positive
/// root of (1 - beta) c^2 + (1 - beta) c - alpha a = 0 (beta < 1).
double eq6_steady_state(double alpha, double beta, double activation) noexcept;

/// The robot's internal state that gland activations read.
struct InternalState {
  /// Seconds since the last successful pickup (or since start).
  double seconds_since_pickup = 0.0;
};

/// a_g(t) in [0, 1] from the perception and internal state; see docs/model.md.
double gland_activation(const ActivationSettings& settings, const Perception& perception,
                        const InternalState& state) noexcept;

/// The nearest blob of a kind (blobs are nearest first), or nullptr.
const Blob* nearest_blob(const Perception& perception, BlobKind kind) noexcept;

/// The nearest blob of every kind (nullptr when none is in sight), exactly as
/// nearest_blob finds each, in one pass over the blobs: a controller tick asks
/// for them a dozen times.
struct NearestBlobs {
  std::array<const Blob*, 5> of{};  // by BlobKind
  const Blob* operator[](BlobKind kind) const noexcept {
    return of[static_cast<std::size_t>(kind)];
  }
};
NearestBlobs nearest_blobs(const Perception& perception) noexcept;

/// gland_activation with the perception's nearest blobs already found.
double gland_activation(const ActivationSettings& settings, const Perception& perception,
                        const NearestBlobs& nearest, const InternalState& state) noexcept;

/// 1 at distance 0 falling linearly to 0 at range_m (clamped).
double nearness(double distance_m, double range_m) noexcept;

}  // namespace endoswarm::controller
