// RIGSTREAM_INLINE: forces inlining of the small hot helpers of the kernels (the vector layer,
// the zfp bit reader), where a call would cost more than the work, and of the zfp bit-plane
// loop into its one caller per block size (in WebAssembly a call also spills the loop's state).
#pragma once

#if defined(__GNUC__)
#define RIGSTREAM_INLINE inline __attribute__((always_inline))
#else
#define RIGSTREAM_INLINE inline
#endif
