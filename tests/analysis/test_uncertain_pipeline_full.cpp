// The Ishigami function through the real pipeline at a larger N (`slow`; the default suite's
// test_uncertain_pipeline.cpp stops at N = 512): one study grown from 128 to 512 and 2048 rows
// (20480 synthetic realizations at the end, about 700 MB in the temporary directory), analysed at
// each N by `riser analyze`. Not larger: 700 MB of files and 82 s are what a slow test may take.
// Set-up and analytic indices: uncertain_pipeline_common.hpp.
#include "uncertain_pipeline_common.hpp"

TEST(UncertainPipelineFull, IshigamiIndicesConvergeAtLargerN) { pipeline::convergence({128, 512, 2048}); }
