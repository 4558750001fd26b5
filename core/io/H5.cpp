#include "core/io/H5.hpp"

#include <sys/stat.h>

namespace riser::h5 {

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    closer_ = o.closer_;
    o.id_ = -1;
  }
  return *this;
}

void Handle::reset() {
  if (id_ >= 0 && closer_) closer_(id_);
  id_ = -1;
}

// HDF5 1.10's atexit handler closes files left open; after a failed flush (disk full) that
// close crashes (SIGSEGV at exit instead of exit status 1). Every File closes itself (RAII), so
// the handler is not needed: H5dont_atexit() must run before the library initialises.
[[maybe_unused]] static const bool kNoAtexit = (H5dont_atexit(), true);

void quietErrors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

void File::fail(const std::string& what, const std::string& object) const {
  throw IoError(path_ + ": " + what + (object.empty() ? "" : " '" + object + "'"));
}

File File::create(const std::string& path) {
  quietErrors();
  File f;
  f.path_ = path;
  hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) f.fail("cannot create HDF5 file", "");
  f.h_ = Handle(id, H5Fclose);
  return f;
}

File File::openRead(const std::string& path) {
  quietErrors();
  File f;
  f.path_ = path;
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) f.fail("no such file", "");
  if (H5Fis_hdf5(path.c_str()) <= 0) f.fail("not a readable HDF5 file (truncated or foreign?)", "");
  hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) f.fail("cannot open HDF5 file", "");
  f.h_ = Handle(id, H5Fclose);
  return f;
}

File File::openReadWrite(const std::string& path) {
  quietErrors();
  File f;
  f.path_ = path;
  hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (id < 0) f.fail("cannot open HDF5 file for writing", "");
  f.h_ = Handle(id, H5Fclose);
  return f;
}

void File::flush() {
  if (H5Fflush(id(), H5F_SCOPE_GLOBAL) < 0) fail("cannot flush", "");
}

bool File::exists(const std::string& object) const {
  if (object == "/" || object.empty()) return true;
  // Check each path component so that a missing intermediate group is not an error.
  std::string partial;
  size_t pos = 0;
  while (pos != std::string::npos) {
    size_t next = object.find('/', pos + 1);
    partial = object.substr(0, next);
    if (partial.size() > 1 && partial != "/") {
      htri_t e = H5Lexists(id(), partial.c_str(), H5P_DEFAULT);
      if (e <= 0) return false;
    }
    pos = next;
  }
  return true;
}

void File::ensureGroup(const std::string& group) {
  size_t pos = 0;
  while (pos != std::string::npos) {
    size_t next = group.find('/', pos + 1);
    std::string partial = group.substr(0, next);
    if (partial.size() > 1 && H5Lexists(id(), partial.c_str(), H5P_DEFAULT) <= 0) {
      hid_t g = H5Gcreate2(id(), partial.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      if (g < 0) fail("cannot create group", partial);
      H5Gclose(g);
    }
    pos = next;
  }
}

static std::string parentOf(const std::string& name) {
  auto p = name.rfind('/');
  if (p == std::string::npos || p == 0) return "/";
  return name.substr(0, p);
}

namespace {
Handle openObject(hid_t file, const std::string& object) {
  hid_t o = H5Oopen(file, object.empty() ? "/" : object.c_str(), H5P_DEFAULT);
  return Handle(o, H5Oclose);
}
}  // namespace

void File::writeAttribute(const std::string& object, const std::string& name, const std::string& value) {
  Handle obj = openObject(id(), object);
  if (!obj) fail("no object for attribute", object);
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), value.empty() ? 1 : value.size());
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr) fail("cannot create attribute", object + "@" + name);
  std::string v = value.empty() ? std::string(1, '\0') : value;
  if (H5Awrite(attr.get(), type.get(), v.data()) < 0) fail("cannot write attribute", object + "@" + name);
}

template <typename T>
static void writeScalarAttr(const File& f, hid_t file, const std::string& object, const std::string& name, T value,
                            hid_t memType) {
  Handle obj = openObject(file, object);
  if (!obj) throw IoError(f.path() + ": no object '" + object + "' for attribute");
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj.get(), name.c_str(), memType, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr || H5Awrite(attr.get(), memType, &value) < 0)
    throw IoError(f.path() + ": cannot write attribute '" + object + "@" + name + "'");
}

void File::writeAttribute(const std::string& object, const std::string& name, double value) {
  writeScalarAttr(*this, id(), object, name, value, H5T_NATIVE_DOUBLE);
}
void File::writeAttribute(const std::string& object, const std::string& name, std::int64_t value) {
  writeScalarAttr(*this, id(), object, name, value, H5T_NATIVE_INT64);
}

bool File::hasAttribute(const std::string& object, const std::string& name) const {
  if (!exists(object)) return false;
  Handle obj = openObject(id(), object);
  return obj && H5Aexists(obj.get(), name.c_str()) > 0;
}

std::string File::readStringAttribute(const std::string& object, const std::string& name) const {
  Handle obj = openObject(id(), object);
  if (!obj) fail("no object", object);
  Handle attr(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attr) fail("missing attribute", object + "@" + name);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) fail("attribute is not a string", object + "@" + name);
  size_t n = H5Tget_size(type.get());
  std::string s(n, '\0');
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem.get(), n);
  H5Tset_strpad(mem.get(), H5T_STR_NULLPAD);
  if (H5Aread(attr.get(), mem.get(), s.data()) < 0) fail("cannot read attribute", object + "@" + name);
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

template <typename T>
static T readScalarAttr(const File& f, hid_t file, const std::string& object, const std::string& name, hid_t memType) {
  Handle obj = openObject(file, object);
  if (!obj) throw IoError(f.path() + ": no object '" + object + "'");
  Handle attr(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attr) throw IoError(f.path() + ": missing attribute '" + object + "@" + name + "'");
  T v{};
  if (H5Aread(attr.get(), memType, &v) < 0)
    throw IoError(f.path() + ": cannot read attribute '" + object + "@" + name + "'");
  return v;
}

double File::readDoubleAttribute(const std::string& object, const std::string& name) const {
  return readScalarAttr<double>(*this, id(), object, name, H5T_NATIVE_DOUBLE);
}
std::int64_t File::readIntAttribute(const std::string& object, const std::string& name) const {
  return readScalarAttr<std::int64_t>(*this, id(), object, name, H5T_NATIVE_INT64);
}

template <typename T>
static void write1d(File& f, const std::string& name, const std::vector<T>& data, hid_t memType, hid_t fileType) {
  f.ensureGroup(parentOf(name));
  hsize_t n = data.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (n > 4096) {
    hsize_t chunk = 4096;
    H5Pset_chunk(dcpl.get(), 1, &chunk);
    H5Pset_deflate(dcpl.get(), 4);
  }
  if (f.exists(name)) H5Ldelete(f.id(), name.c_str(), H5P_DEFAULT);
  Handle ds(H5Dcreate2(f.id(), name.c_str(), fileType, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
            H5Dclose);
  if (!ds) throw IoError(f.path() + ": cannot create dataset '" + name + "'");
  if (n > 0 && H5Dwrite(ds.get(), memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw IoError(f.path() + ": cannot write dataset '" + name + "'");
}

void File::write(const std::string& name, const std::vector<double>& data) {
  write1d(*this, name, data, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE);
}
void File::write(const std::string& name, const std::vector<std::int64_t>& data) {
  write1d(*this, name, data, H5T_NATIVE_INT64, H5T_STD_I64LE);
}
void File::write(const std::string& name, const std::vector<std::uint64_t>& data) {
  write1d(*this, name, data, H5T_NATIVE_UINT64, H5T_STD_U64LE);
}

void File::writeString(const std::string& name, const std::string& text) {
  ensureGroup(parentOf(name));
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), text.empty() ? 1 : text.size());
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  if (exists(name)) H5Ldelete(id(), name.c_str(), H5P_DEFAULT);
  Handle ds(H5Dcreate2(id(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            H5Dclose);
  if (!ds) fail("cannot create dataset", name);
  std::string v = text.empty() ? std::string(1, '\0') : text;
  if (H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) fail("cannot write", name);
}

std::string File::readString(const std::string& name) const {
  if (!exists(name)) fail("missing dataset", name);
  Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds) fail("cannot open dataset", name);
  Handle type(H5Dget_type(ds.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) fail("dataset is not a string", name);
  size_t n = H5Tget_size(type.get());
  std::string s(n, '\0');
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem.get(), n);
  H5Tset_strpad(mem.get(), H5T_STR_NULLPAD);
  if (H5Dread(ds.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, s.data()) < 0) fail("cannot read", name);
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

std::vector<hsize_t> File::shape(const std::string& name) const {
  if (!exists(name)) fail("missing dataset", name);
  Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds) fail("cannot open dataset", name);
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail("cannot read shape of", name);
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

template <typename T>
static std::vector<T> readAll(const File& f, const std::string& name, hid_t memType) {
  if (!f.exists(name)) throw IoError(f.path() + ": missing dataset '" + name + "'");
  Handle ds(H5Dopen2(f.id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds) throw IoError(f.path() + ": cannot open dataset '" + name + "'");
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) throw IoError(f.path() + ": cannot size dataset '" + name + "'");
  std::vector<T> v(static_cast<size_t>(n));
  if (n > 0 && H5Dread(ds.get(), memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw IoError(f.path() + ": cannot read dataset '" + name + "' (corrupt?)");
  return v;
}

std::vector<double> File::readDoubles(const std::string& name) const {
  return readAll<double>(*this, name, H5T_NATIVE_DOUBLE);
}
std::vector<std::int64_t> File::readInts(const std::string& name) const {
  return readAll<std::int64_t>(*this, name, H5T_NATIVE_INT64);
}
std::vector<std::uint64_t> File::readUInts(const std::string& name) const {
  return readAll<std::uint64_t>(*this, name, H5T_NATIVE_UINT64);
}

void File::createFrames(const std::string& name, hsize_t nz, hsize_t ny) {
  ensureGroup(parentOf(name));
  hsize_t dims[3] = {0, nz, ny};
  hsize_t maxdims[3] = {H5S_UNLIMITED, nz, ny};
  hsize_t chunk[3] = {1, nz, ny};
  Handle space(H5Screate_simple(3, dims, maxdims), H5Sclose);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(dcpl.get(), 3, chunk);
  H5Pset_shuffle(dcpl.get());
  H5Pset_deflate(dcpl.get(), 4);
  Handle ds(H5Dcreate2(id(), name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
            H5Dclose);
  if (!ds) fail("cannot create dataset", name);
}

void File::appendFrame(const std::string& name, const std::vector<double>& frame) {
  Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds) fail("cannot open dataset", name);
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  hsize_t dims[3];
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  if (frame.size() != dims[1] * dims[2]) fail("frame of wrong size for", name);
  hsize_t newdims[3] = {dims[0] + 1, dims[1], dims[2]};
  if (H5Dset_extent(ds.get(), newdims) < 0) fail("cannot extend", name);
  Handle fspace(H5Dget_space(ds.get()), H5Sclose);
  hsize_t start[3] = {dims[0], 0, 0};
  hsize_t count[3] = {1, dims[1], dims[2]};
  H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  Handle mspace(H5Screate_simple(3, count, nullptr), H5Sclose);
  if (H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, mspace.get(), fspace.get(), H5P_DEFAULT, frame.data()) < 0)
    fail("cannot write frame of", name);
}

void File::copyFrom(const File& src, const std::string& name) {
  ensureGroup(parentOf(name));
  if (exists(name)) H5Ldelete(id(), name.c_str(), H5P_DEFAULT);
  if (H5Ocopy(src.id(), name.c_str(), id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
    fail("cannot copy '" + name + "' from " + src.path() + " into", "");
}

std::vector<double> File::readFrame(const std::string& name, hsize_t t) const {
  auto dims = shape(name);
  if (dims.size() != 3) fail("expected a [time, z, y] dataset", name);
  if (t >= dims[0]) fail("frame index out of range in", name);
  Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  Handle fspace(H5Dget_space(ds.get()), H5Sclose);
  hsize_t start[3] = {t, 0, 0};
  hsize_t count[3] = {1, dims[1], dims[2]};
  H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  Handle mspace(H5Screate_simple(3, count, nullptr), H5Sclose);
  std::vector<double> v(dims[1] * dims[2]);
  if (H5Dread(ds.get(), H5T_NATIVE_DOUBLE, mspace.get(), fspace.get(), H5P_DEFAULT, v.data()) < 0)
    fail("cannot read frame of", name);
  return v;
}

}  // namespace riser::h5
