#pragma once
//! Structure-of-arrays particle state: one contiguous array per field. Position (y, z) only
//! (the flow is 2-D in the mean), velocity and spin 3-D (docs/MODEL.md §1). Per-species constants
//! live in the scene, not here.
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

namespace riser {

//! Make room for n elements growing the capacity by 1/4 rather than the library's doubling: the
//! particle count of a riser wanders by +-30 % about its mean, and doubling left the arrays at up
//! to twice the memory they need (the target: <= 200 bytes per particle, sort buffers included).
template <class Vec>
void reserveGrowth(Vec& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(std::max(n, v.capacity() + v.capacity() / 4));
}

struct ParticleStore {
  std::vector<double> y, z;         // [m]
  std::vector<double> vx, vy, vz;   // [m/s]
  std::vector<double> wx, wy, wz;   // [rad/s]

  std::size_t size() const { return y.size(); }
  void reserve(std::size_t n) {
    for (auto* a : arrays()) a->reserve(n);
  }
  void resize(std::size_t n) {
    for (auto* a : arrays()) a->resize(n);
  }
  //! Room for n particles with 1/4 growth (reserveGrowth); call before push / resize.
  void grow(std::size_t n) {
    for (auto* a : arrays()) reserveGrowth(*a, n);
  }
  void push(double py, double pz, double pvx, double pvy, double pvz, double pwx = 0, double pwy = 0, double pwz = 0) {
    y.push_back(py), z.push_back(pz);
    vx.push_back(pvx), vy.push_back(pvy), vz.push_back(pvz);
    wx.push_back(pwx), wy.push_back(pwy), wz.push_back(pwz);
  }
  std::vector<std::vector<double>*> arrays() { return {&y, &z, &vx, &vy, &vz, &wx, &wy, &wz}; }
  //! The eight arrays' data, in the order of arrays() (no allocation: for per-cell loops).
  std::array<double*, 8> data() { return {y.data(), z.data(), vx.data(), vy.data(), vz.data(), wx.data(), wy.data(), wz.data()}; }
  std::vector<const std::vector<double>*> arrays() const { return {&y, &z, &vx, &vy, &vz, &wx, &wy, &wz}; }
  static constexpr const char* names[8] = {"y", "z", "vx", "vy", "vz", "wx", "wy", "wz"};
};

}  // namespace riser
