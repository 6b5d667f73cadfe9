// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The stages that Surfel's fit and the paper's fit share (fit.cpp,
/// fit_paper.cpp): the analysis of the samples, the choice of spacing and
/// the result's statistics. Internal to the model library.

#include "fit.h"
#include "spatial_index.h"

#include <string>
#include <vector>

namespace surfel::model::fitting {

/// The samples as both fits start from them: duplicates joined, with their
/// normals (given or estimated), boundary flags and spacing.
struct SampleAnalysis {
    std::vector<Vec3> points, normals;
    std::vector<bool> onBoundary;
    double spacing = 0;   ///< of a hexagonal lattice as dense as the samples
};

/// The finest spacing a fit takes, in units of the samples' noise (fit.cpp
/// says why), and the reach of noisy samples' normals in the same units.
inline constexpr double kNoiseSpacing = 2.5;

/// Throws FitError for points with no surface (too few, not finite, identical, collinear).
void validate(const std::vector<Vec3>& points);
/// Greedy thinning in input order: keeps a point unless a kept one lies
/// within `radius`. Returns the kept indices.
std::vector<int> thin(const std::vector<Vec3>& p, double radius);
/// Reports progress; false when the caller cancels.
bool report(const FitOptions& o, const std::string& stage, double fraction);
/// The editable surface's parameters: spacing, co-normality and co-circularity.
Params fitParams(double r0, int threads);
/// Fills the stats' sample counts, noise, boundaries and the topology to fit.
SampleAnalysis analyseSamples(const std::vector<Vec3>& input, const FitOptions& o, FitStats& st);
/// Checks r0 and sets it and the largest gap in the stats; throws FitError
/// for a spacing that would need an absurd number of particles.
void setSpacing(double r0, const SampleAnalysis& a, const FitOptions& o, FitStats& st);
/// Removes the particles no face of the fit's mesh has, and triangulates
/// again; returns how many went (fit_cleanup.cpp says why).
int dropStrays(FitResult& res, const TriangulationOptions& options);
/// Removes the particles of the mesh's islands: pieces of a few faces (at
/// most 40, and 1% of the mesh) whose every vertex lies within 2.5 r0 of
/// a larger piece. Noise leaves particles standing off the surface by
/// about a spacing, and where a few of them triangulate together they are
/// a second layer over the surface, or a patch a gap apart from it inside
/// a hole, not a part of their own. The mesh must be of the world's
/// particles, vertex i particle i. Returns how many went.
int dropIslands(World& w, const Mesh& mesh, double r0);
/// Frees every particle of the result, counts it and measures how far it
/// reaches from the samples; analyses res.mesh (made by the caller).
void finish(FitResult& res, const SpatialIndex& samples);

}  // namespace surfel::model::fitting
