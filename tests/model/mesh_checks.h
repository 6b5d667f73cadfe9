// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What an importer checks of a mesh, asserted from the topology report.

#include "model/triangulate.h"

#include <QtTest>

namespace surfel::test {

/// Edge- and vertex-manifold, consistently wound, no degenerate or duplicate
/// face; faces may be wound against their corners' normals (a hole filled
/// across a fold has such faces).
inline void verifyManifoldMesh(const model::TopologyReport& t) {
    QCOMPARE(t.nonManifoldEdges, 0);
    QCOMPARE(t.nonManifoldVertices, 0);
    QCOMPARE(t.inconsistentEdges, 0);
    QCOMPARE(t.degenerateFaces, 0);
    QCOMPARE(t.duplicateFaces, 0);
}

/// Manifold as above, and every face wound along its normals.
inline void verifyCleanMesh(const model::TopologyReport& t) {
    verifyManifoldMesh(t);
    if (QTest::currentTestFailed()) return;
    QCOMPARE(t.flippedFaces, 0);
}

}  // namespace surfel::test
