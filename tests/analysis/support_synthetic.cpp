#include "support_synthetic.hpp"

#include <unistd.h>

#include <gsl/gsl_errno.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <random>

#include "core/io/H5.hpp"

namespace synth {

namespace {
// As riser's main does: GSL reports through return codes, which the analysis checks.
const bool kGslQuiet = (gsl_set_error_handler_off(), true);
}  // namespace

void writeRealization(const std::string& path, const Run& r) {
  auto f = riser::h5::File::create(path);
  f.writeAttribute("/", "scene", r.scene);
  f.writeAttribute("/", "scene_hash", r.scene_hash);
  f.writeAttribute("/", "seed", static_cast<std::int64_t>(r.seed));
  f.writeAttribute("/", "version", std::string("test"));
  f.writeAttribute("/", "status", r.status);
  std::vector<double> st = r.series_time;
  std::vector<std::int64_t> inj(r.injected.begin(), r.injected.end()), dom(r.in_domain.begin(), r.in_domain.end()),
      top(r.left_top.begin(), r.left_top.end()), bot(r.left_bottom.begin(), r.left_bottom.end());
  if (st.empty()) {
    // A developed riser: the domain holds 50 particles from the first sample on; what enters
    // leaves, 10 a sample at the bottom and the rest at the top.
    for (int k = 0; k <= 10; ++k) {
      st.push_back(0.1 * k);
      inj.push_back(100 * k);
      dom.push_back(k > 0 ? 50 : 0);
      bot.push_back(10 * k + ((!r.mass_ok && k == 7) ? 1 : 0));
      top.push_back(k > 0 ? 90 * k - 50 : 0);
    }
  }
  f.write("/series/time", st);
  f.write("/series/injected", inj);
  f.write("/series/particles_in_domain", dom);
  f.write("/series/left_top", top);
  f.write("/series/left_bottom", bot);
  if (!r.with_fields) return;
  f.ensureGroup("/fields");
  f.writeAttribute("/fields", "width", r.width);
  f.writeAttribute("/fields", "height", r.height);
  f.writeAttribute("/fields", "ny", static_cast<std::int64_t>(r.ny));
  f.writeAttribute("/fields", "nz", static_cast<std::int64_t>(r.nz));
  f.createFrames("/fields/solid_fraction", r.nz, r.ny);
  for (std::size_t t = 0; t < r.times.size(); ++t) {
    std::vector<double> fr(static_cast<std::size_t>(r.nz) * r.ny);
    for (int iz = 0; iz < r.nz; ++iz)
      for (int iy = 0; iy < r.ny; ++iy) fr[iz * r.ny + iy] = r.field(static_cast<int>(t), iz, iy);
    f.appendFrame("/fields/solid_fraction", fr);
  }
  if (r.with_counts) {
    f.createFrames("/fields/particle_count", r.nz, r.ny);
    for (std::size_t t = 0; t < r.times.size(); ++t) {
      std::vector<double> fr(static_cast<std::size_t>(r.nz) * r.ny);
      for (int iz = 0; iz < r.nz; ++iz)
        for (int iy = 0; iy < r.ny; ++iy)
          fr[iz * r.ny + iy] = r.count ? r.count(static_cast<int>(t), iz, iy)
                                       : std::round(r.field(static_cast<int>(t), iz, iy) / r.kappa);
      f.appendFrame("/fields/particle_count", fr);
    }
  }
  const std::pair<const char*, const std::function<double(int, int, int)>*> extra[] = {
      {"/fields/pressure", &r.pressure}, {"/fields/gas_velocity_z", &r.gas_vz}, {"/fields/particle_velocity_z", &r.particle_vz}};
  for (const auto& [name, fn] : extra) {
    if (!*fn) continue;
    f.createFrames(name, r.nz, r.ny);
    for (std::size_t t = 0; t < r.times.size(); ++t) {
      std::vector<double> fr(static_cast<std::size_t>(r.nz) * r.ny);
      for (int iz = 0; iz < r.nz; ++iz)
        for (int iy = 0; iy < r.ny; ++iy) fr[iz * r.ny + iy] = (*fn)(static_cast<int>(t), iz, iy);
      f.appendFrame(name, fr);
    }
  }
  f.write("/fields/time", r.times);
}

TempDir::TempDir() {
  static std::atomic<int> n{0};
  path = std::filesystem::temp_directory_path() /
         ("riser-ana-test-" + std::to_string(getpid()) + "-" + std::to_string(n++));
  std::filesystem::remove_all(path);
  std::filesystem::create_directories(path);
}
TempDir::~TempDir() {
  std::error_code ec;
  if (!std::getenv("RISER_KEEP_TMP")) std::filesystem::remove_all(path, ec);
}

std::vector<std::vector<double>> readField(const std::string& path) {
  auto f = riser::h5::File::openRead(path);
  auto dims = f.shape("/fields/solid_fraction");
  std::vector<std::vector<double>> out;
  for (hsize_t t = 0; t < dims[0]; ++t) out.push_back(f.readFrame("/fields/solid_fraction", t));
  return out;
}

}  // namespace synth
