// SPDX-License-Identifier: GPL-3.0-or-later
// The README's numbers against the commands beside them: the test reads the
// README itself, runs each cheap command it shows and fails where a figure
// differs from what the command prints today. What it checks:
//  - the gallery: each figure's `surfel run` command, then the particle
//    counts, components, boundary loops, genus and Euler characteristic its
//    "asserted outcome" states;
//  - the stability table's rows of 200-particle generators and of the
//    figures: the step, the margin and the topology before and after, as
//    resources/stability-table.sh prints them;
//  - the size of the malformed-input corpus.
// Timings are not checked here: the README states them as ratios or ranges
// from one run, and the benchmarks print them.
#include <QDir>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

namespace {

QString readme() {
    QFile f(SURFEL_SOURCE_DIR "/README.md");
    if (!f.open(QIODevice::ReadOnly)) qFatal("cannot read the README");
    return QString::fromUtf8(f.readAll());
}

struct Run {
    int code;
    QString out, err;
};

Run surfel(const QStringList& args) {
    QProcess p;
    p.setWorkingDirectory(SURFEL_SOURCE_DIR);
    p.start(SURFEL_EXE, args);
    if (!p.waitForFinished(300000)) qFatal("surfel did not finish");
    return {p.exitCode(), QString::fromUtf8(p.readAllStandardOutput()), QString::fromUtf8(p.readAllStandardError())};
}

QJsonObject info(const QString& scene) { return QJsonDocument::fromJson(surfel({"info", scene, "--json"}).out.toUtf8()).object(); }

/// The README's table rows (`| ... |`) after the header line that starts
/// with `header`, up to the first line that is not a row.
QStringList tableRows(const QString& text, const QString& header) {
    QStringList rows;
    const QStringList lines = text.split('\n');
    int k = 0;
    while (k < lines.size() && !lines[k].startsWith(header)) ++k;
    for (k += 2; k < lines.size() && lines[k].startsWith('|'); ++k) rows << lines[k];
    return rows;
}

QStringList cells(const QString& row) {
    QStringList c = row.split('|');
    c.removeFirst();
    c.removeLast();
    for (QString& s : c) s = s.trimmed();
    return c;
}

int wordNumber(const QString& w) {
    static const QStringList words{"no", "one", "two", "three", "four"};
    bool ok = false;
    const int n = w.toInt(&ok);
    return ok ? n : int(words.indexOf(w));
}

/// "1 / 0 / 1 (spacing 0.980)", as resources/stability-table.sh writes it.
QString topologyCell(const QJsonObject& o) {
    return QString("%1 / %2 / %3 (spacing %4)")
        .arg(o["components"].toInt()).arg(o["boundary_loops"].toInt()).arg(o["genus"].toInt())
        .arg(o["mean_nearest_spacing"].toDouble() / o["r0"].toDouble(), 0, 'f', 3);
}

}  // namespace

class TestReadme : public QObject {
    Q_OBJECT
private slots:
    void galleryOutcomesAreWhatTheCommandsGive_data();
    void galleryOutcomesAreWhatTheCommandsGive();
    void stabilityRowsAreWhatTheScriptPrints_data();
    void stabilityRowsAreWhatTheScriptPrints();
    void corpusSizeIsTheStatedOne();

private:
    QTemporaryDir m_dir;
};

void TestReadme::galleryOutcomesAreWhatTheCommandsGive_data() {
    QTest::addColumn<QString>("command");
    QTest::addColumn<QString>("outcome");
    const QStringList rows = tableRows(readme(), "| | figure | command | asserted outcome |");
    QVERIFY(rows.size() >= 7);
    for (const QString& row : rows) {
        const QStringList c = cells(row);
        QCOMPARE(c.size(), 4);
        const QString command = c[2].section('`', 1, 1);
        QTest::newRow(qPrintable(command.section(' ', 2, 2))) << command << c[3];
    }
}

void TestReadme::galleryOutcomesAreWhatTheCommandsGive() {
    QFETCH(QString, command);
    QFETCH(QString, outcome);
    // the run half of "surfel run :weld ... -o weld.surfel && surfel render ..."
    QStringList args = command.section(" && ", 0, 0).split(' ', Qt::SkipEmptyParts);
    QCOMPARE(args.takeFirst(), QString("surfel"));
    const int o = int(args.indexOf("-o"));
    QVERIFY(o > 0);
    args[o + 1] = m_dir.filePath(args[o + 1]);
    const Run r = surfel(args);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QJsonObject result = info(args[o + 1]);
    int claims = 0;
    // "504 → 538 particles"
    const QRegularExpressionMatch counts = QRegularExpression("(\\d+) → (\\d+) particles").match(outcome);
    if (counts.hasMatch()) {
        ++claims;
        const QRegularExpressionMatch printed = QRegularExpression("particles (\\d+) -> (\\d+)").match(r.out);
        QVERIFY2(printed.hasMatch(), qPrintable(r.out));
        QCOMPARE(printed.captured(1), counts.captured(1));
        QCOMPARE(printed.captured(2), counts.captured(2));
    }
    // "one component", "two components"
    const QRegularExpressionMatch parts = QRegularExpression("\\b(one|two|three) components?\\b").match(outcome);
    if (parts.hasMatch()) {
        ++claims;
        QCOMPARE(result["components"].toInt(), wordNumber(parts.captured(1)));
    }
    // "genus 1", "genus 0 → 1", "of genus 0": the last number is the end's
    const QRegularExpressionMatch genus = QRegularExpression("genus (\\d+)(?: → (\\d+))?").match(outcome);
    if (genus.hasMatch()) {
        ++claims;
        QCOMPARE(result["genus"].toInt(), (genus.captured(2).isEmpty() ? genus.captured(1) : genus.captured(2)).toInt());
    }
    const QRegularExpressionMatch loops = QRegularExpression("\\b(one|two) boundary loops?\\b").match(outcome);
    if (loops.hasMatch()) {
        ++claims;
        QCOMPARE(result["boundary_loops"].toInt(), wordNumber(loops.captured(1)));
    }
    if (outcome.startsWith("closed")) {
        ++claims;
        QCOMPARE(result["boundary_loops"].toInt(), 0);
    }
    const QRegularExpressionMatch euler = QRegularExpression("Euler characteristic (-?\\d+)").match(outcome);
    if (euler.hasMatch()) {
        ++claims;
        QCOMPARE(result["euler_characteristic"].toInt(), euler.captured(1).toInt());
    }
    qInfo("%d claims checked: %s", claims, qPrintable(outcome));
    QVERIFY2(claims > 0 || outcome.contains("60°"), "no checkable claim in the outcome");
}

void TestReadme::stabilityRowsAreWhatTheScriptPrints_data() {
    QTest::addColumn<QString>("row");
    const QStringList rows = tableRows(readme(), "| scene | r0 | dt (tau) | margin | before:");
    QVERIFY(rows.size() >= 20);
    for (const QString& row : rows) {
        const QString scene = cells(row)[0];
        if (scene.endsWith(" 200") || scene.endsWith("(after its timeline)")) QTest::newRow(qPrintable(scene)) << row;
    }
}

void TestReadme::stabilityRowsAreWhatTheScriptPrints() {
    QFETCH(QString, row);
    const QStringList c = cells(row);
    const QString name = c[0], scene = m_dir.filePath("scene.surfel"), relaxed = m_dir.filePath("relaxed.surfel");
    QCOMPARE(c[1], QString("1"));
    const QString made = name.section(' ', 0, 0);
    if (name.endsWith("(after its timeline)")) QCOMPARE(surfel({"run", ":" + made, "-o", scene}).code, 0);
    else QCOMPARE(surfel({"new", made, "--count", name.section(' ', 1, 1), "-o", scene}).code, 0);
    const QString before = topologyCell(info(scene));
    // the steps the table's header names: "| after 10000 steps |"
    const QString steps = QRegularExpression("\\| scene \\| r0 \\| dt \\(tau\\) \\|.*\\| after (\\d+) steps \\|").match(readme()).captured(1);
    QVERIFY(!steps.isEmpty());
    const Run r = surfel({"relax", scene, "--steps", steps, "-o", relaxed});
    QCOMPARE(r.code, 0);
    const QRegularExpressionMatch step = QRegularExpression("^dt ([^ ]+) tau.*stability margin ([^x]+)x", QRegularExpression::MultilineOption).match(r.out);
    QVERIFY2(step.hasMatch(), qPrintable(r.out));
    const QString printed = QString("| %1 | 1 | %2 | %3x | %4 | %5 |").arg(name, step.captured(1), step.captured(2), before, topologyCell(info(relaxed)));
    QCOMPARE(printed, row);
}

void TestReadme::corpusSizeIsTheStatedOne() {
    const QRegularExpressionMatch m = QRegularExpression("`tests/data/bad/` holds (\\d+) malformed files").match(readme());
    QVERIFY(m.hasMatch());
    QCOMPARE(int(QDir(SURFEL_SOURCE_DIR "/tests/data/bad").entryList(QDir::Files).size()), m.captured(1).toInt());
}

QTEST_GUILESS_MAIN(TestReadme)
#include "test_readme.moc"
