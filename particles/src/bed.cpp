// Bed file I/O. Values are serialised byte by byte in little-endian order (not by dumping
// structs), so files are portable across compilers and byte orders; the FNV-1a hash catches
// truncation and corruption.
#include "particles/bed.hpp"

#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include <fmt/format.h>

namespace dem::particles {
namespace {

constexpr char cMagic[8] = {'S', 'E', 'E', 'D', 'B', 'E', 'D', '\0'};

std::uint64_t fnv1a(const std::vector<unsigned char>& bytes, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= bytes[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

class Writer {
 public:
  void u64(std::uint64_t v) {
    for (int k = 0; k < 8; ++k) mBytes.push_back(static_cast<unsigned char>(v >> (8 * k)));
  }
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) mBytes.push_back(static_cast<unsigned char>(v >> (8 * k)));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void vec(const Vec3& v) {
    f64(v.x());
    f64(v.y());
    f64(v.z());
  }
  void str(const std::string& s) {
    u64(s.size());
    mBytes.insert(mBytes.end(), s.begin(), s.end());
  }
  void raw(const char* p, std::size_t n) { mBytes.insert(mBytes.end(), p, p + n); }
  std::vector<unsigned char>& bytes() { return mBytes; }

 private:
  std::vector<unsigned char> mBytes;
};

class Reader {
 public:
  explicit Reader(const std::vector<unsigned char>& b, std::size_t end) : mB(b), mEnd(end) {}
  bool ok() const { return mOk; }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    if (!need(8)) return 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(mB[mPos++]) << (8 * k);
    return v;
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    if (!need(4)) return 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(mB[mPos++]) << (8 * k);
    return v;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  double f64() { return std::bit_cast<double>(u64()); }
  Vec3 vec() {
    const double x = f64(), y = f64(), z = f64();
    return {x, y, z};
  }
  std::string str() {
    const std::uint64_t n = u64();
    if (!need(n)) return {};
    std::string s(mB.begin() + static_cast<std::ptrdiff_t>(mPos), mB.begin() + static_cast<std::ptrdiff_t>(mPos + n));
    mPos += n;
    return s;
  }
  bool need(std::uint64_t n) {
    if (!mOk || n > mEnd - mPos) mOk = false;
    return mOk;
  }
  std::size_t pos() const { return mPos; }
  void skip(std::size_t n) {
    if (need(n)) mPos += n;
  }

 private:
  const std::vector<unsigned char>& mB;
  std::size_t mEnd;
  std::size_t mPos = 0;
  bool mOk = true;
};

}  // namespace

void Bed::updateBounds() {
  if (radii.empty()) {
    lo = hi = Vec3::Zero();
    return;
  }
  lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (std::size_t i = 0; i < radii.size(); ++i) {
    lo = lo.cwiseMin(centres[i] - Vec3::Constant(radii[i]));
    hi = hi.cwiseMax(centres[i] + Vec3::Constant(radii[i]));
  }
}

double Bed::topHeight() const {
  double top = radii.empty() ? 0.0 : -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < radii.size(); ++i) top = std::max(top, centres[i].z() + radii[i]);
  return top;
}

std::expected<void, std::string> Bed::validate() const {
  const std::size_t s = radii.size(), b = bodyPosition.size();
  if (centres.size() != s || bodyOf.size() != s) return std::unexpected("bed: centres, radii and bodyOf differ in size");
  if (bodyOrientation.size() != b || bodyTemplate.size() != b || bodyScale.size() != b)
    return std::unexpected("bed: bodyPosition, bodyOrientation, bodyTemplate and bodyScale differ in size");
  for (std::size_t i = 0; i < s; ++i) {
    if (bodyOf[i] < 0 || static_cast<std::size_t>(bodyOf[i]) >= b)
      return std::unexpected(fmt::format("bed: bodyOf[{}] = {} is not a body index in [0, {})", i, bodyOf[i], b));
    if (!(radii[i] > 0.0)) return std::unexpected(fmt::format("bed: radii[{}] = {} must be > 0", i, radii[i]));
  }
  return {};
}

Bed bedFromInsertion(const InsertionResult& r, const std::string& material, std::uint64_t seed) {
  Bed bed;
  bed.material = material;
  bed.seed = seed;
  bed.centres = r.sphereCentres;
  bed.radii = r.sphereRadii;
  bed.bodyOf = r.sphereBody;
  for (const Placement& p : r.placements) {
    bed.bodyPosition.push_back(p.pose.translation());
    bed.bodyOrientation.emplace_back(p.pose.linear());
    bed.bodyTemplate.push_back(p.templateIndex);
    bed.bodyScale.push_back(p.scale);
  }
  bed.updateBounds();
  return bed;
}

std::expected<void, std::string> saveBed(const Bed& bed, const std::string& path) {
  if (auto ok = bed.validate(); !ok) return std::unexpected(fmt::format("{}: {}", path, ok.error()));
  Writer w;
  w.raw(cMagic, sizeof cMagic);
  w.u32(Bed::cVersion);
  w.u32(0);
  w.u64(bed.sphereCount());
  w.u64(bed.bodyCount());
  w.u64(bed.seed);
  w.str(bed.material);
  w.str(bed.description);
  w.vec(bed.lo);
  w.vec(bed.hi);
  for (std::size_t i = 0; i < bed.sphereCount(); ++i) {
    w.vec(bed.centres[i]);
    w.f64(bed.radii[i]);
    w.i32(bed.bodyOf[i]);
  }
  for (std::size_t i = 0; i < bed.bodyCount(); ++i) {
    w.vec(bed.bodyPosition[i]);
    const Quat& q = bed.bodyOrientation[i];
    w.f64(q.w());
    w.f64(q.x());
    w.f64(q.y());
    w.f64(q.z());
    w.i32(bed.bodyTemplate[i]);
    w.f64(bed.bodyScale[i]);
  }
  const std::uint64_t h = fnv1a(w.bytes(), w.bytes().size());
  w.u64(h);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return std::unexpected(fmt::format("{}: cannot open for writing", path));
  out.write(reinterpret_cast<const char*>(w.bytes().data()), static_cast<std::streamsize>(w.bytes().size()));
  if (!out) return std::unexpected(fmt::format("{}: write failed", path));
  return {};
}

std::expected<Bed, std::string> loadBed(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::unexpected(fmt::format("{}: cannot open the bed file", path));
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto fail = [&](const std::string& what) { return std::unexpected(fmt::format("{}: {}", path, what)); };
  if (bytes.size() < sizeof cMagic + 8 + 8 || std::memcmp(bytes.data(), cMagic, sizeof cMagic) != 0)
    return fail("not a seedlab bed file (bad magic)");
  const std::size_t body = bytes.size() - 8;
  Reader tail(bytes, bytes.size());
  tail.skip(body);
  if (tail.u64() != fnv1a(bytes, body)) return fail("checksum mismatch (file truncated or corrupted)");
  Reader r(bytes, body);
  r.skip(sizeof cMagic);
  const std::uint32_t version = r.u32();
  if (version != Bed::cVersion)
    return fail(fmt::format("bed file version {} is not supported (this build reads version {})", version, Bed::cVersion));
  r.u32();
  const std::uint64_t ns = r.u64(), nb = r.u64();
  Bed bed;
  bed.seed = r.u64();
  bed.material = r.str();
  bed.description = r.str();
  bed.lo = r.vec();
  bed.hi = r.vec();
  constexpr std::uint64_t cSphereBytes = 4 * 8 + 4, cBodyBytes = 7 * 8 + 4 + 8;
  if (!r.ok() || ns > (body - r.pos()) / cSphereBytes || nb > (body - r.pos()) / cBodyBytes ||
      ns * cSphereBytes + nb * cBodyBytes != body - r.pos())
    return fail("sizes in the header do not match the file length");
  for (std::uint64_t i = 0; i < ns; ++i) {
    bed.centres.push_back(r.vec());
    bed.radii.push_back(r.f64());
    bed.bodyOf.push_back(r.i32());
  }
  for (std::uint64_t i = 0; i < nb; ++i) {
    bed.bodyPosition.push_back(r.vec());
    const double w = r.f64(), x = r.f64(), y = r.f64(), z = r.f64();
    bed.bodyOrientation.emplace_back(w, x, y, z);
    bed.bodyTemplate.push_back(r.i32());
    bed.bodyScale.push_back(r.f64());
  }
  if (!r.ok()) return fail("unexpected end of data");
  if (auto ok = bed.validate(); !ok) return fail(ok.error());
  return bed;
}

}  // namespace dem::particles
