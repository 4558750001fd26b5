#pragma once
//! Thin RAII adapter over the HDF5 C API: every failing call becomes riser::IoError naming
//! the file and the object. Used by the writer in core and the readers in analysis.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/util/Errors.hpp"

namespace riser::h5 {

//! Owns one hid_t and closes it with the matching H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  ~Handle() { reset(); }
  void reset();
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

//! A file opened for writing (truncating) or reading.
class File {
 public:
  static File create(const std::string& path);
  static File openRead(const std::string& path);
  static File openReadWrite(const std::string& path);
  const std::string& path() const { return path_; }
  hid_t id() const { return h_.get(); }
  void flush();
  void close() { h_.reset(); }

  bool exists(const std::string& object) const;  // group or dataset, '/a/b' form
  void ensureGroup(const std::string& group);

  // Attributes on the root group ("/") or any object.
  void writeAttribute(const std::string& object, const std::string& name, const std::string& value);
  void writeAttribute(const std::string& object, const std::string& name, double value);
  void writeAttribute(const std::string& object, const std::string& name, std::int64_t value);
  std::string readStringAttribute(const std::string& object, const std::string& name) const;
  double readDoubleAttribute(const std::string& object, const std::string& name) const;
  std::int64_t readIntAttribute(const std::string& object, const std::string& name) const;
  bool hasAttribute(const std::string& object, const std::string& name) const;

  // Whole 1-D datasets.
  void write(const std::string& name, const std::vector<double>& data);
  void write(const std::string& name, const std::vector<std::int64_t>& data);
  void write(const std::string& name, const std::vector<std::uint64_t>& data);
  void writeString(const std::string& name, const std::string& text);
  std::vector<double> readDoubles(const std::string& name) const;
  std::vector<std::int64_t> readInts(const std::string& name) const;
  std::vector<std::uint64_t> readUInts(const std::string& name) const;
  std::string readString(const std::string& name) const;
  std::vector<hsize_t> shape(const std::string& name) const;

  //! Chunked, deflate-compressed, extendible dataset of frames [t, nz, ny]; appendFrame adds one.
  void createFrames(const std::string& name, hsize_t nz, hsize_t ny);
  void appendFrame(const std::string& name, const std::vector<double>& frame);
  //! Copies object `name` (dataset or group, with contents) from `src` into this file.
  void copyFrom(const File& src, const std::string& name);
  //! Reads frame t of a [t, nz, ny] dataset (row-major z then y).
  std::vector<double> readFrame(const std::string& name, hsize_t t) const;

 private:
  std::string path_;
  Handle h_;
  [[noreturn]] void fail(const std::string& what, const std::string& object) const;
};

//! Silences HDF5's own error stack printing (we report through exceptions).
void quietErrors();

}  // namespace riser::h5
