#pragma once
// The stored bytes of every dataset of an HDF5 file, for the bitwise comparisons of the core's and
// the ensemble's tests (one copy: tests/core/support_compare.hpp and tests/ensemble/Support.hpp use it).
#include <hdf5.h>

#include <map>
#include <string>
#include <vector>

namespace riser_testdata {

namespace detail {
inline herr_t collectNames(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}
}  // namespace detail

//! The stored bytes of every dataset of an HDF5 file, by path (variable-length strings as their
//! text); empty if the file cannot be opened.
inline std::map<std::string, std::string> datasetBytes(const std::string& path) {
  std::map<std::string, std::string> out;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return out;
  std::vector<std::string> names;
  H5Lvisit(f, H5_INDEX_NAME, H5_ITER_INC, detail::collectNames, &names);
  for (auto& n : names) {
    hid_t o = H5Oopen(f, n.c_str(), H5P_DEFAULT);
    if (o < 0) continue;
    if (H5Iget_type(o) == H5I_DATASET) {
      hid_t t = H5Dget_type(o), sp = H5Dget_space(o);
      hssize_t count = H5Sget_simple_extent_npoints(sp);
      std::string bytes;
      if (H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) > 0) {
        std::vector<char*> v(static_cast<std::size_t>(count));
        hid_t mt = H5Tcopy(H5T_C_S1);
        H5Tset_size(mt, H5T_VARIABLE);
        if (count > 0 && H5Dread(o, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0) {
          for (auto* c : v) bytes += std::string(c ? c : "") + '\0';
          H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, v.data());
        }
        H5Tclose(mt);
      } else {
        bytes.resize(static_cast<std::size_t>(count) * H5Tget_size(t));
        if (count > 0) H5Dread(o, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
      }
      out["/" + n] = bytes;
      H5Tclose(t);
      H5Sclose(sp);
    }
    H5Oclose(o);
  }
  H5Fclose(f);
  return out;
}

}  // namespace riser_testdata
