#pragma once
namespace riser::app {
//! `riser bench ...`; argv[0] is "bench".
int benchMain(int argc, char** argv);
}  // namespace riser::app
