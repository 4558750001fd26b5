#pragma once
//! The program's version string (the project version of CMakeLists.txt), written into every
//! output and checkpoint.

namespace riser {

const char* programVersion();

}  // namespace riser
