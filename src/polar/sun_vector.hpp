// Beyond the paper: the sun's direction from every polarized pixel at once, the eigenvector
// method of the bio-inspired polarization compasses, and the heading it gives with its 1σ.
//
// Single-scattering model: the E-vector e of every sky pixel is perpendicular to the sun
// direction s (and to the ray). Each pixel's measured AoP A and its ray r give e up to sign: in
// camera axes e ∝ (cos A, sin A, e_z) with e·r = 0. Rotated into the level frame (roll and pitch,
// seed 001 eq. 22, heading 0), every e_L must satisfy s·e_L = 0, so s minimises
//
//   f(s) = sᵀ S s,   S = Σ w e_L e_Lᵀ   over |s| = 1,
//
// the eigenvector of S's smallest eigenvalue: one 3×3 eigenproblem per frame. The AoP noise
// adds Σ w var(A) (de/dA)(de/dA)ᵀ to S, which is not isotropic and would pull s toward the rays
// (more so the more the camera tilts); it is taken out, with σ_Q from the Stokes image's own
// redundancy (StokesImage::qu_noise): errors-in-variables least squares.
//
// In closed form: with normalised image coordinates (x, y) (ray v = (x, y, 1)), a = (1, 0, −x),
// b = (0, 1, −y) and P = √(Q² + U²), e ∝ cos A·a + sin A·b and the half-angle identities give
//
//   ê êᵀ = m / tr m,   m = (P + Q) a aᵀ + (P − Q) b bᵀ + U (a bᵀ + b aᵀ),
//
// linear in (P, Q, U): a pixel costs one square root and two divisions and no angle, and its
// noise term, var(A)·|de/dA|²·(I − r̂ r̂ᵀ − ê êᵀ), is closed too (|de/dA|² = 4P²|v|²/(tr m)²).
// The image is swept row by row, block by block, in SIMD lanes, with no per-pixel storage.
//
// Weights: the AoP noise of a pixel is σ_2A = σ_n / √(Q² + U²) (σ_n the Stokes noise), and a
// turn δ of e about the ray moves s·e by δ·sin γ (γ: the angle from the ray to the sun), so the
// weight is (Q² + U²) / sin²γ once a first s gives γ, times a Cauchy factor on the residual in
// units of its robust σ (clouds, glare and multiple scattering break the model locally).
//
// Heading: with the sun's elevation from the ephemeris, s lies on the cone
// s(φ) = (cos el cos φ, cos el sin φ, −sin el) (NED, up is −z), and f(s(φ)) is a trigonometric
// polynomial of degree 2 in φ, minimised in O(1) per evaluation from S alone; ψ = azimuth − φ. The
// two lowest minima (about 180° apart where the cone is flat, a low sun) are told apart by f and
// by the Rayleigh DoP pattern. The free eigenvector's elevation is a check on time, place and
// model.
//
// 1σ: a delete-one-block jackknife over a grid of image blocks (S minus one block's scatter,
// the heading solved again), so that errors correlated over the sky (clouds, a model that is
// wrong in one part of it) count; it grows as the sun nears the zenith, where the azimuth of s
// is ill defined.
#pragma once

#include "horizon/camera.hpp"
#include "horizon/polar.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace horizon::polar {

struct SunVectorParams {
  double min_dop = 0.03;           // less polarized pixels carry no direction
  int pixel_step = 1;              // every pixel_step-th row and column (1: every pixel)
  int blocks_x = 4, blocks_y = 4;  // the jackknife's grid
  int reweightings = 1;            // passes with the sin²γ and Cauchy weights after the first
  double cauchy_scale = 3.0;       // the Cauchy factor's scale, × the residuals' robust σ
  void validate() const;
};

// A sampled pixel in camera axes: its unit E-vector e, its unit ray r, the base weight
// w = Q² + U² and its DoP; for the robust scale and the DoP vote, on an even grid of a few
// thousand pixels.
struct SkyPixel {
  float ex, ey, ez, rx, ry, rz;
  float w, dop;
};
// Reused across frames, so that a frame at a steady size allocates nothing.
struct SunVectorWorkspace {
  std::vector<SkyPixel> sample;
  std::vector<float> residuals;
  std::vector<cv::Matx33d> block_scatter;
};

struct SunVectorFit {
  bool valid = false;
  double heading_deg = 0;                // [0, 360)
  double heading_sigma_deg = 0;          // the block jackknife's 1σ
  double uncompensated_heading_deg = 0;  // the same scatter with the camera taken as level
  double free_elevation_deg = 0;         // the elevation of the unconstrained eigenvector
  double residual_deg = 0;               // weighted RMS of the E-vectors' angle from ⟂ s
  double dop = 0;                        // mean DoP of the pixels used
  int pixels = 0;
  int blocks = 0;  // blocks with pixels (the jackknife's K)
};

// `level`: the camera's roll and pitch (compensation); `sun`: the ephemeris. Pixels under
// params.min_dop or not `stokes.valid` are left out.
void fit_sun_vector(const StokesImage& stokes, const CameraModel& cam, const Attitude& level, const SunPosition& sun,
                    const SunVectorParams& params, SunVectorWorkspace& ws, SunVectorFit& out);

}  // namespace horizon::polar
