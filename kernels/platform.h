#pragma once
// One marker for code that runs on both backends (the pbrt-v4 habit): under nvcc it expands to
// __host__ __device__, under g++ to nothing, so kernels/ compiles with either compiler.
#if defined(__CUDACC__)
#define MM_HD __host__ __device__
#define MM_DEVICE_LAMBDA [=] __host__ __device__
#else
#define MM_HD
#define MM_DEVICE_LAMBDA [=]
#endif

#define MM_INLINE MM_HD inline
