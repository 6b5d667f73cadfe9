// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Fitting a particle surface to scattered 3-D points (paper section 7, note
/// 7.3-7.4), with the analysis of the samples it needs: spacing, oriented
/// normals and boundaries.
///
/// The method: a fixed particle at (a thinned subset of) the samples, oriented
/// by the local point neighbourhood; growth by the growing rule until the gaps
/// close, relaxing the new particles between the fixed ones; then the samples
/// are released, each tied to its sample by a point-to-plane spring, so the
/// surface's own energies smooth the noise. An open surface grows only where
/// samples surround the new particle within the largest gap to bridge, so its
/// boundaries, and holes wider than that gap, stay open.

#include "triangulate.h"
#include "world.h"

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace surfel::model {

/// Points that no surface can be fitted to; what() says why.
class FitError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

enum class FitTopology { Auto, Open, Closed };

struct FitOptions {
    FitTopology topology = FitTopology::Auto;   ///< Auto: open where the samples have a boundary
    double spacing = 0;        ///< particle spacing r0; 0: that of a hexagonal lattice as dense as the samples
    double maxGap = 0;         ///< (absolute) largest gap an open surface bridges; 0: 5 r0.
                               ///< Nothing is made farther than 2 r0 from the samples, or half of an explicit maxGap.
    int settleSteps = 40;      ///< steps relaxing grown particles after each growth round
    int maxRounds = 60;        ///< growth rounds at most
    int releaseSteps = 250;    ///< steps after the samples are released
    int threads = 0;           ///< solver threads, 0: all cores
    /// The points' own normals (a scan's), one per point and used as they are
    /// oriented, unless their signs are plainly inconsistent (a box's opposite
    /// faces given the same normal), when their directions are used with the
    /// estimate's signs; empty: estimated from each point's neighbours and
    /// oriented consistently.
    std::vector<Vec3> normals;
    /// Called between stages and during relaxation with what it is doing and
    /// the fraction done; returning false cancels the fit.
    std::function<bool(const std::string& stage, double fraction)> progress;
};

struct FitStats {
    int samples = 0;           ///< input points
    int distinctSamples = 0;   ///< after joining duplicates
    int seeds = 0;             ///< samples that became particles
    int grown = 0;             ///< particles made by growth
    int rounds = 0;            ///< growth rounds run
    int strays = 0;            ///< particles removed at the end for having no face (off the surface)
    int islands = 0;           ///< particles removed for making a small piece against a larger one (a second layer)
    int crowded = 0;           ///< particles removed at the end for standing too close to another (under 0.75 r0)
    int normalsTurned = 0;     ///< given normals turned over: the file's signs were not consistent (see FitOptions::normals)
    int particles = 0;         ///< in the result
    int boundarySamples = 0;   ///< samples on a boundary of the point set
    int boundaryChains = 0;    ///< boundaries found in the samples (connected runs of boundary samples)
    bool closed = false;       ///< the topology fitted
    double farthest = 0;       ///< (r0) the largest distance from a particle of the result to its nearest sample
    double r0 = 0, maxGap = 0;
    double noise = 0;          ///< (absolute) the samples' noise across the surface, as estimateNoise finds it
};

struct FitResult {
    World world;               ///< the particle surface, free to edit (no springs, nothing fixed)
    Mesh mesh;                 ///< its triangulation
    TopologyReport topology;
    FitStats stats;
    bool cancelled = false;
};

/// Spacing of the hexagonal lattice with the samples' density, the median
/// over samples of a 10-nearest-neighbour estimate. Scale invariant, and the
/// same for grid-like and random sampling of one density.
double estimateSpacing(const std::vector<Vec3>& points);

/// Unit normals from the plane of each point's `neighbours` nearest, oriented
/// consistently by propagation along a minimum spanning tree of the
/// neighbour graph (Hoppe et al. 1992), each connected part outwards from its
/// centroid on balance.
std::vector<Vec3> estimateNormals(const std::vector<Vec3>& points, int neighbours = 12);

/// The samples' noise across the surface: the median over samples of the
/// standard deviation of their 12 nearest neighbours from the plane fitted
/// through them (corrected for the plane's three degrees of freedom). On
/// clean samples of a smooth surface it is what the curvature bends them
/// by, a small fraction of the spacing.
double estimateNoise(const std::vector<Vec3>& points);

/// Samples on a boundary of the point set: an angular gap of more than
/// `gapDegrees` among their nearest neighbours in the tangent plane.
std::vector<bool> boundarySamples(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                  double gapDegrees = 135);

/// Fits a surface; throws FitError for point sets with no surface (too few,
/// non-finite, identical or collinear points, or a spacing that would need
/// an absurd number of particles).
FitResult fit(const std::vector<Vec3>& points, const FitOptions& options = {});

/// The paper's fit (note 7.3-7.4): a fixed particle at every distinct sample,
/// oriented by its normal, with the surface potentials on throughout; the
/// growing rule fills closed data and the stretching rule, limited to the
/// largest gap, open data; then the samples are released and the surface
/// relaxes. No sampled surface holds the particles and nothing keeps them
/// near the samples: it is the method as published, for comparison with
/// fit(). r0 is the samples' spacing unless options.spacing is given.
FitResult fitPaper(const std::vector<Vec3>& points, const FitOptions& options = {});

/// The point of triangle abc nearest to q.
Vec3 closestPointOnTriangle(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c);

struct MeshDistance {
    double mean = 0, max = 0;   ///< absolute
};
/// Distance from each point to the nearest face of the mesh (faces at the
/// point's few nearest vertices: exact for meshes as fine as the points).
MeshDistance distanceToMesh(const std::vector<Vec3>& points, const Mesh& mesh);

}  // namespace surfel::model
