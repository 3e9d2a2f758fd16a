// CSV and .npy tables: round trips against numpy, errors that name the place, atomic writes.
#include <gtest/gtest.h>

#include <cmath>

#include "headmotion/error.h"
#include "headmotion/table.h"
#include "test_support.h"

using namespace headmotion;
using namespace headmotion::test;

namespace {
std::string csvError(const std::string& text) {
    return inputErrorOf([&] { parseCsv(text, "x.csv"); });
}
Table sample() {
    Table t;
    t.columns = {"time", "rx", "ry"};
    t.rows.resize(3, 3);
    t.rows << 0.0, 0.1, -2.5e-7, 0.01, 1.0 / 3.0, 4.0, 0.02, -1e10, 0.5;
    return t;
}
}  // namespace

TEST(Table, CsvRoundTrip) {
    TempDir dir;
    writeTable(dir.file("t.csv"), sample());
    EXPECT_EQ(readFile(dir.file("t.csv")).substr(0, 12), "time,rx,ry\n0");
    const Table back = readCsv(dir.file("t.csv"));
    EXPECT_EQ(back.columns, sample().columns);
    ASSERT_EQ(back.rows.rows(), 3);
    EXPECT_LT((back.rows - sample().rows).cwiseAbs().maxCoeff() / 1e10, 1e-9);
    EXPECT_NEAR(back.rows(1, 1), 1.0 / 3.0, 1e-9);
}

TEST(Table, NpyOpensInNumpy) {
    TempDir dir;
    writeTable(dir.file("t.npy"), sample());
    const auto r = run("/usr/bin/python3 -c \"import numpy as n; a=n.load('" + dir.file("t.npy") +
                       "'); print(a.shape, a.dtype, repr(a[1,1]), repr(a[2,1]))\"");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.out, "(3, 3) float64 0.3333333333333333 -10000000000.0\n");
    EXPECT_EQ(readNpy(dir.file("t.npy")), sample().rows);
}

TEST(Table, CsvErrorsNameLineAndField) {
    EXPECT_EQ(csvError("a,b\n1,2\n3,x\n"), "x.csv:line 3, field 2: not a number: 'x'");
    EXPECT_EQ(csvError("a,b\n1,2,3\n"), "x.csv:line 2: expected 2 fields, got 3");
    EXPECT_EQ(csvError(""), "x.csv: empty CSV file (no header row)");
    EXPECT_TRUE(std::isnan(parseCsv("a\nnan\n", "x.csv").rows(0, 0)));
    EXPECT_EQ(parseCsv("# comment\r\na , b\r\n1, 2\r\n", "x.csv").rows(0, 1), 2.0);
}

TEST(Table, FailedWriteLeavesEarlierFileUntouched) {
    TempDir dir;
    const std::string path = dir.file("keep.csv");
    writeFile(path, "precious\n");
    EXPECT_THROW(writeFileAtomically(path, [](std::ostream& out) {
                     out << "half";
                     throw InputError("boom");
                 }),
                 InputError);
    EXPECT_EQ(readFile(path), "precious\n");
    // No temporary left behind.
    const auto r = run("ls " + shellQuote(dir.path()));
    EXPECT_EQ(r.out, "keep.csv\n");
}

TEST(Table, TruncatedNpyIsAnError) {
    TempDir dir;
    writeTable(dir.file("t.npy"), sample());
    const std::string full = readFile(dir.file("t.npy"));
    writeFile(dir.file("cut.npy"), full.substr(0, full.size() - 8));
    try {
        readNpy(dir.file("cut.npy"));
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("cut.npy:byte 128: truncated"), std::string::npos) << e.what();
    }
}

TEST(Table, AFileLargerThanTheLimitIsRefusedBeforeItIsRead) {
    TempDir dir;
    const std::string path = dir.file("huge.csv");
    // A sparse 3 GiB file: no disk used, and the reader must not try to hold it.
    ASSERT_EQ(run("truncate -s 3G " + shellQuote(path)).exitCode, 0);
    const std::string e = inputErrorOf([&] { readCsv(path); });
    EXPECT_EQ(e, path + ": larger than 1024 MiB: not a text file");
    EXPECT_EQ(inputErrorOf([&] { readTextFile(path, std::size_t(256) << 20, "ratings"); }),
              path + ": larger than 256 MiB: not a ratings file");
    writeFile(dir.file("small.csv"), "a\n1\n");
    EXPECT_EQ(readTextFile(dir.file("small.csv"), 4, "tiny"), "a\n1\n");
    EXPECT_FALSE(inputErrorOf([&] { readTextFile(dir.file("small.csv"), 3, "tiny"); }).empty());
}
