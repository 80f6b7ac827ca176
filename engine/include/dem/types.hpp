#pragma once
/// Basic math types and ids shared by every part of the engine (SI units throughout).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace dem {

using Vec3 = Eigen::Vector3d;      ///< (unit: as the quantity: m, m/s, N ...)
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;   ///< unit quaternion, body frame -> world frame
using Pose = Eigen::Isometry3d;    ///< rigid transform, body/wall frame -> world frame

using MaterialId = std::int32_t;   ///< index into World's material table
using BodyIndex = std::int32_t;    ///< index of a rigid body (single sphere or clump)
using SphereIndex = std::int32_t;  ///< index of an element sphere
using WallIndex = std::int32_t;    ///< index of a wall

}  // namespace dem
