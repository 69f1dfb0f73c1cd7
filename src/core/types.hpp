// Small value types shared by every part of the engine.
#pragma once

#include <Eigen/Core>
#include <Eigen/Dense>

namespace flowarrest {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using IVec3 = Eigen::Vector3i;

}  // namespace flowarrest
