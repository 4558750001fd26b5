#pragma once
//! Reading a user-supplied text file (a scene, a study spec) with a bound: only a regular file of
//! at most kMaxTextFileBytes, so that `/dev/zero`, a FIFO or a huge file is refused at once
//! instead of being read forever or exhausting memory (docs/HARDENING.md).
#include <cstddef>
#include <string>

namespace riser {

//! 16 MiB: far above any scene or spec (the largest shipped spec is a few KiB).
constexpr std::size_t kMaxTextFileBytes = std::size_t{16} << 20;

//! The whole contents of `path`. Throws SceneError (bad input, exit 2) naming the file and what
//! was expected when it cannot be opened, is not a regular file (device, FIFO, socket,
//! directory) or holds more than `max_bytes`. `what` says what the file is for ("scene",
//! "study spec") and appears in the message. A FIFO is opened without blocking, so a pipe
//! nobody writes to cannot hang the caller.
std::string readTextFile(const std::string& path, const std::string& what, std::size_t max_bytes = kMaxTextFileBytes);

}  // namespace riser
