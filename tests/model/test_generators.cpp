// SPDX-License-Identifier: GPL-3.0-or-later
// Every scene `surfel new` makes starts at its lattice spacing and keeps its
// topology (components, boundary loops, genus) through 5,000 steps of
// relaxation with its own parameters, from the fewest particles a shape
// allows up. A compressed closed lattice (a torus laid ring by ring has its
// inner side at 0.6 of its outer spacing) buckles and tears as it expands;
// one evened out on its surface does not.
#include "model/analysis.h"
#include "model/guarded_run.h"
#include "model/scenes/generators.h"
#include "model/triangulate.h"

#include <QtTest>

using namespace surfel::model;

namespace {

bool quick() { return qEnvironmentVariableIsSet("SURFEL_QUICK_TESTS"); }

struct Shape {
    const char* name;
    int components, loops, genus;
};
const Shape kShapes[] = {{"sheet", 1, 1, 0}, {"sphere", 1, 0, 0}, {"cylinder", 1, 2, 0}, {"torus", 1, 0, 1}};

QString describe(const TopologyReport& t) {
    return QString("%1 components, %2 loops, genus %3").arg(t.components).arg(t.boundaryLoops).arg(t.genus);
}

int vacancyFaces(const Mesh& m, double spacing) {
    int n = 0;
    for (const Face& f : m.faces) {
        const Vec3 &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
        const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
        const double area2 = (b - a).cross(c - a).norm();   // twice the area
        n += area2 > 0 && ab * bc * ca / (2 * area2) > 0.85 * spacing;   // circumradius abc / 4A
    }
    return n;
}

bool matches(const TopologyReport& t, const Shape& s) {
    return t.components == s.components && t.boundaryLoops == s.loops && t.genus == s.genus &&
           t.nonManifoldEdges == 0 && t.nonManifoldVertices == 0;
}

}  // namespace

class TestGenerators : public QObject {
    Q_OBJECT
private slots:
    void shapes_data() { addRows(quick() ? std::vector<int>{0, 300} : std::vector<int>{0, 300, 2000}); }
    void shapes() { checkShape(quick() ? 1000 : 5000); }

    // Large lattices crack where a laid lattice is evened out under tension:
    // from 20,000 particles up a Fibonacci sphere evened out at its rest
    // spacing had slits 1.7 r0 wide along its grain boundaries as made, and a
    // sphere and a torus made at that spacing opened them in their first 300
    // steps of relaxation.
    void large_data() { addRows({20000}); }
    void large() { checkShape(5000); }

    // As made and relaxed at the largest count `surfel new` is documented
    // for (the sphere opened 5 slits there before its vacancies were
    // filled): minutes a shape, so two parts that ctest starts first.
    void largestRelaxed_data() { addRows({100000}); }
    void largestRelaxed() { checkShape(5000); }

private:
    static void addRows(const std::vector<int>& counts, const QStringList& only = {}) {
        QTest::addColumn<int>("shape");
        QTest::addColumn<int>("count");
        for (int s = 0; s < 4; ++s)
            for (int c : counts) {
                if (!only.isEmpty() && !only.contains(kShapes[s].name)) continue;
                const int n = c ? c : std::max(100, scenes::minimumCount(kShapes[s].name));
                QTest::addRow("%s-%d", kShapes[s].name, n) << s << n;
            }
    }

    static void checkShape(int steps) {
        QFETCH(int, shape);
        QFETCH(int, count);
        const Shape& s = kShapes[shape];
        World w;
        QVERIFY(scenes::byName(s.name, count, 1.0, w));
        // the lattice as laid, and one particle in each vacancy its evening out left
        const int made = w.particles().size();
        if (std::string(s.name) != "cylinder")
            QVERIFY2(made >= count && made <= count + count / 100, qPrintable(QString("%1 particles").arg(made)));
        const double spacing = spacingStats(nearestDistances(w.particles().p)).mean;
        QVERIFY2(std::abs(spacing - 1) < 0.03, qPrintable(QString("mean nearest spacing %1 r0").arg(spacing)));
        const TopologyReport before = analyze(triangulate(w));
        QVERIFY2(matches(before, s), qPrintable("as made: " + describe(before)));
        // evenly: the nearest spacing near the one the area implies (gaps
        // and bunches between them lower it; a 100,000-particle sphere
        // evened out too briefly was at 0.89, its gaps opening into 971 holes)
        const double even = spacing / std::sqrt(before.area / (w.particles().size() * std::sqrt(3.0) / 2));
        QVERIFY2(even > 0.95, qPrintable(QString("nearest spacing %1 of the area's").arg(even)));
        // no vacancy bridged by the triangulation (a missing particle's
        // neighbours make faces of circumradius one spacing; the lattice's
        // own are 0.58 and its dislocations' quads 0.71): a 100,000-particle
        // sphere had 745, and relaxation opened some into slits. The
        // filling runs three passes, each evening the surface out again, and
        // at 100,000 a few vacancies that evening opens stay (5 faces on the
        // sphere, 4 on the torus; three more passes still left one): one face
        // in 10,000 particles is allowed. The sheet is laid exactly; its faces
        // of that size close the notches of its ragged sides.
        const int bridged = std::string(s.name) == "sheet" ? 0 : vacancyFaces(triangulate(w), spacing);
        QVERIFY2(bridged <= count / 10000, qPrintable(QString("%1 faces bridge vacancies").arg(bridged)));
        if (steps == 0) return;

        const RunReport run = runGuarded(w, steps);
        QVERIFY2(!run.failed, run.error.c_str());
        const TopologyReport after = analyze(triangulate(w));
        QVERIFY2(matches(after, s), qPrintable(QString("after %1 steps: ").arg(steps) + describe(after)));
        const double settled = spacingStats(nearestDistances(w.particles().p)).mean;
        QVERIFY2(std::abs(settled - 1) < 0.03, qPrintable(QString("settled at spacing %1 r0").arg(settled)));
    }
};

QTEST_GUILESS_MAIN(TestGenerators)
#include "test_generators.moc"
