// SPDX-License-Identifier: GPL-3.0-or-later
// The parameter table: each key reaches its own field, and the scene file
// carries every entry through a round trip.
#include "model/io/scene_file.h"
#include "model/param_table.h"

#include <QtTest>
#include <set>
#include <string>

using namespace surfel::model;

namespace {

/// A valid value other than the default: numbers 10% larger (0.1 where they
/// are 0), counts one more, switches flipped.
double nudged(const ParamDef& d, const Params& p) {
    const double v = d.get(p);
    switch (d.type) {
    case ParamDef::Type::Number: return v == 0 ? 0.1 : 1.1 * v;
    case ParamDef::Type::Integer: return v + 1;
    case ParamDef::Type::Switch: return v != 0 ? 0 : 1;
    }
    return v;
}

std::string describe(const ParamDef& d) { return std::string("param ") + d.key; }

}  // namespace

class TestParamTable : public QObject {
    Q_OBJECT
private slots:
    void keysAreUniqueAndFound() {
        std::set<std::string> keys;
        for (const ParamDef& d : paramTable()) {
            QVERIFY2(keys.insert(d.key).second, d.key);
            QCOMPARE(findParam(d.key), &d);
            const int accessors = (d.number != nullptr) + (d.integer != nullptr) + (d.flag != nullptr);
            QVERIFY2(accessors == 1, d.key);
        }
        for (const char* special : {"spacing", "integrator", "gravity"}) QVERIFY(!keys.count(special));
        QVERIFY(findParam("no_such_key") == nullptr);
    }

    // Setting one entry changes that entry's field and no other entry's: a
    // copied accessor pointing at the wrong field fails here.
    void eachKeyReachesItsOwnField() {
        const Params defaults;
        for (const ParamDef& d : paramTable()) {
            Params p;
            const double v = nudged(d, p);
            d.set(p, v);
            QVERIFY2(!(p == defaults), describe(d).c_str());
            QCOMPARE(d.get(p), v);
            for (const ParamDef& other : paramTable())
                if (&other != &d) QVERIFY2(other.get(p) == other.get(defaults), (describe(d) + " moved " + other.key).c_str());
        }
    }

    // Each entry, changed alone, survives the scene file: what is written by
    // the table is read back by it into the same field.
    void everyEntrySurvivesTheSceneFile() {
        for (const ParamDef& d : paramTable()) {
            Params p;
            d.set(p, nudged(d, p));
            const auto problems = p.problems();
            QVERIFY2(problems.empty(), (describe(d) + ": " + (problems.empty() ? "" : problems.front())).c_str());
            World w(p);
            const World back = io::parseScene(io::serializeScene(w), "param table");
            QVERIFY2(back.params() == p, describe(d).c_str());
        }
    }

    // The dock's entries have what a box needs.
    void dockedEntriesAreComplete() {
        int docked = 0;
        for (const ParamDef& d : paramTable()) {
            if (!d.inDock()) continue;
            ++docked;
            if (d.type == ParamDef::Type::Number) QVERIFY2(d.step > 0 && d.decimals > 0, d.key);
            if (d.type == ParamDef::Type::Switch) QVERIFY2(d.text != nullptr, d.key);
        }
        QVERIFY(docked >= 10);
        QVERIFY(findParam("dt")->inDock());   // the dock puts the integrator and gravity beside it
    }
};

QTEST_GUILESS_MAIN(TestParamTable)
#include "test_param_table.moc"
