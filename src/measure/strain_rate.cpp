#include "measure/strain_rate.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace flowarrest {

StrainRate strain_rate(const Mat3& velocity_gradient) {
  StrainRate r;
  r.velocity_gradient = velocity_gradient;
  r.strain_rate = 0.5 * (velocity_gradient + velocity_gradient.transpose());
  r.volumetric_rate = r.strain_rate.trace();
  const Mat3 deviator = r.strain_rate - (r.volumetric_rate / 3.0) * Mat3::Identity();
  r.shear_rate = std::sqrt(0.5 * deviator.cwiseProduct(deviator).sum());
  return r;
}

StrainRate mean_strain_rate(const Mat3& integral_at_start, const Mat3& integral_at_end,
                            double duration) {
  if (!(duration > 0.0)) {
    throw InputError("duration", std::to_string(duration),
                     "the averaging interval must be positive");
  }
  return strain_rate((integral_at_end - integral_at_start) / duration);
}

double shear_rate(const Mat3& velocity_gradient) {
  return strain_rate(velocity_gradient).shear_rate;
}

}  // namespace flowarrest
