// The one way estimation/ includes Eigen: every estimation file includes this header first, so
// all translation units agree on the macros below (a mismatch would be an ODR violation).
//  - EIGEN_RUNTIME_NO_MALLOC: tests can call Eigen::internal::set_is_malloc_allowed(false) to
//    turn any hidden heap allocation inside Eigen into an assertion failure.
//  - EIGEN_STACK_ALLOCATION_LIMIT: the GP's matrices have fixed maximum sizes (up to 256 x 256,
//    512 KiB) and live inline in heap-allocated owner objects; Eigen's default 128 KiB limit
//    would reject those types at compile time.
#pragma once

#if defined(EIGEN_WORLD_VERSION) && !defined(COMMAP_EIGEN_CONFIGURED)
#error "Eigen was included before estimation/eigen_config.hpp: include it first (see its comment)"
#endif
#define COMMAP_EIGEN_CONFIGURED 1

#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#ifndef EIGEN_STACK_ALLOCATION_LIMIT
#define EIGEN_STACK_ALLOCATION_LIMIT (1024 * 1024)
#endif

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace commap::estimation {

// Compile-time capacities (see README.md, "Fixed memory").
inline constexpr int kMaxInducing = 256;      // inducing pairs M
inline constexpr int kMaxMeanFeatures = 3;    // constant, path-loss slope, walls
inline constexpr int kBlock = 128;            // readings / queries processed per GEMM block
inline constexpr int kInputDim = 4;           // (x_src, y_src, x_dst, y_dst)

using MatMM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxInducing, kMaxInducing>;
using VecM = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxInducing, 1>;
using RowVecM = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxInducing>;
// M x (a block of readings): kernel values between inducing pairs and a block of inputs.
using MatMB = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxInducing, kBlock>;
using MatMP = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxInducing, kMaxMeanFeatures>;
using MatPP = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxMeanFeatures, kMaxMeanFeatures>;
using VecP = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxMeanFeatures, 1>;
using VecB = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kBlock, 1>;
using RowVecB = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kBlock>;
using MatPB = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxMeanFeatures, kBlock>;
// Inducing pairs, one column each: (x_src, y_src, x_dst, y_dst).
using MatZ = Eigen::Matrix<double, kInputDim, Eigen::Dynamic, Eigen::ColMajor, kInputDim, kMaxInducing>;
using MatXB = Eigen::Matrix<double, kInputDim, Eigen::Dynamic, Eigen::ColMajor, kInputDim, kBlock>;

}  // namespace commap::estimation
