#pragma once
//! Structure-of-arrays particle state: one contiguous array per field. Position (y, z) only
//! (the flow is 2-D in the mean), velocity and spin 3-D (PHYSICS.md §1). Per-species constants
//! live in the scene, not here.
#include <cstddef>
#include <vector>

namespace riser {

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
  void push(double py, double pz, double pvx, double pvy, double pvz, double pwx = 0, double pwy = 0, double pwz = 0) {
    y.push_back(py), z.push_back(pz);
    vx.push_back(pvx), vy.push_back(pvy), vz.push_back(pvz);
    wx.push_back(pwx), wy.push_back(pwy), wz.push_back(pwz);
  }
  std::vector<std::vector<double>*> arrays() { return {&y, &z, &vx, &vy, &vz, &wx, &wy, &wz}; }
  std::vector<const std::vector<double>*> arrays() const { return {&y, &z, &vx, &vy, &vz, &wx, &wy, &wz}; }
  static constexpr const char* names[8] = {"y", "z", "vx", "vy", "vz", "wx", "wy", "wz"};
};

}  // namespace riser
