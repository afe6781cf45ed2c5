#include "amdtdc/control/tdc.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace amdtdc::control {

TdcController::TdcController(const TdcParams& params) : params_(params) {
  if (!(params.bhat_per_kg > 0.0) || !std::isfinite(params.bhat_per_kg)) {
    throw std::invalid_argument("TdcParams::bhat_per_kg must be a finite number > 0");
  }
  if (!(params.ref_freq_hz > 0.0) || !(params.ref_damping > 0.0)) {
    throw std::invalid_argument("TdcParams: ref_freq_hz and ref_damping must be > 0");
  }
  const double omega_m = 2.0 * std::numbers::pi * params.ref_freq_hz;
  inv_bhat_ = 1.0 / params.bhat_per_kg;
  a_disp_ = -omega_m * omega_m;
  a_vel_ = -2.0 * params.ref_damping * omega_m;
}

}  // namespace amdtdc::control
