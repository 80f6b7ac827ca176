#pragma once
/// A prepared particle bed (e.g. a settled soil sample) that rigs save once and reuse for
/// every replicate instead of settling again.
///
/// File format "SEEDBED" version 1 (binary, little-endian, IEEE-754 doubles):
///   magic "SEEDBED\0" (8 bytes), u32 version, u32 reserved (0),
///   u64 sphere count S, u64 body count B, u64 seed,
///   u64 n + n bytes material name, u64 n + n bytes description,
///   6 doubles bounds (lo xyz, hi xyz),
///   S x (3 doubles centre, 1 double radius, i32 bodyOf),
///   B x (3 doubles position, 4 doubles orientation w x y z, i32 template, 1 double scale),
///   u64 FNV-1a 64-bit hash of every byte before it.
/// Loading checks magic, version, sizes, the hash and the index ranges; errors name the file.
#include <cstdint>
#include <expected>
#include <span>
#include <string>
#include <vector>

#include "dem/types.hpp"
#include "particles/packing.hpp"

namespace dem::particles {

/// A bed of rigid multi-sphere bodies (world frame, unit: m).
struct Bed {
  static constexpr std::uint32_t cVersion = 1;  ///< file format version written by saveBed

  std::vector<Vec3> centres;       ///< element sphere centres (unit: m)
  std::vector<double> radii;       ///< element sphere radii (unit: m)
  std::vector<int> bodyOf;         ///< body index of each sphere
  std::vector<Vec3> bodyPosition;  ///< centre of mass of each body (unit: m)
  std::vector<Quat> bodyOrientation;  ///< principal frame -> world of each body
  std::vector<int> bodyTemplate;   ///< index into the caller's template list (-1 = unknown)
  std::vector<double> bodyScale;   ///< length scale of the template (1 = as is)
  std::string material = "soil";   ///< material name of the bed particles
  std::string description;         ///< free text (how it was made)
  std::uint64_t seed = 0;          ///< random seed it was generated with
  Vec3 lo = Vec3::Zero();          ///< lower corner of the spheres' bounds (unit: m), set by updateBounds()
  Vec3 hi = Vec3::Zero();          ///< upper corner (unit: m)

  std::size_t sphereCount() const { return radii.size(); }        ///< number of element spheres
  std::size_t bodyCount() const { return bodyPosition.size(); }   ///< number of bodies
  /// Sets lo / hi to the bounding box of the spheres.
  void updateBounds();
  /// Array sizes agree and indices are in range; the message names the field.
  std::expected<void, std::string> validate() const;
  /// Highest sphere top (centre z + radius) (unit: m); 0 for an empty bed.
  double topHeight() const;
};

/// The bed of an insertion result (before settling).
Bed bedFromInsertion(const InsertionResult& r, const std::string& material, std::uint64_t seed);

/// Writes the bed (format above).
std::expected<void, std::string> saveBed(const Bed& bed, const std::string& path);
/// Reads a bed written by saveBed.
std::expected<Bed, std::string> loadBed(const std::string& path);

}  // namespace dem::particles
