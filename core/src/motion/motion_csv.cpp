// The head-motion CSV (motion_csv.h).
#include "headmotion/motion_csv.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "headmotion/error.h"
#include "headmotion/table.h"

namespace headmotion {

long motionColumn(const Table& table, const std::string& name) {
    for (std::size_t i = 0; i < table.columns.size(); ++i) {
        std::string header;
        for (char c : table.columns[i])
            if (c != ' ' && c != '\t' && c != '"') header += char(std::tolower(static_cast<unsigned char>(c)));
        if (header == name) return long(i);
    }
    return -1;
}

namespace {

std::string sixDecimals(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6f", v);
    return buf;
}

MotionTrack fromTable(const Table& t, const std::string& name, Takes takes) {
    const long ct = motionColumn(t, "time"), cx = motionColumn(t, "rx"), cy = motionColumn(t, "ry"), cz = motionColumn(t, "rz");
    const long cv = motionColumn(t, "valid"), cs = motionColumn(t, "speaking"), ck = motionColumn(t, "take");
    for (const auto& [c, label] : {std::pair{ct, "time"}, {cx, "rx"}, {cy, "ry"}, {cz, "rz"}})
        if (c < 0) {
            std::string header;
            for (const auto& h : t.columns) header += (header.empty() ? "" : ",") + h;
            failInput(name, atLine(t.lines.empty() ? 1 : t.lines.front() - 1),
                      std::string("no '") + label + "' column (a head-motion CSV has time,rx,ry,rz; header: " + header.substr(0, 80) + ")");
        }
    const Eigen::Index n = t.rows.rows();
    if (n == 0) failInput(name, "", "no rows after the header");
    MotionTrack m;
    m.source = name;
    m.hasValid = cv >= 0;
    m.hasSpeaking = cs >= 0;
    m.hasTake = ck >= 0;
    m.time.resize(std::size_t(n));
    m.rotvec.resize(3, n);
    m.valid.assign(std::size_t(n), 1);
    m.speaking.assign(std::size_t(n), 1);
    m.take.assign(std::size_t(n), 0);
    for (Eigen::Index i = 0; i < n; ++i) {
        const long line = t.lineOf(i);
        if (cv >= 0) {
            const double v = t.rows(i, cv);
            if (v != 0 && v != 1) failInput(name, atField(line, cv + 1), "valid must be 0 or 1");
            m.valid[std::size_t(i)] = v != 0 ? 1 : 0;
        }
        const bool measured = m.valid[std::size_t(i)] != 0;
        for (long c : {ct, cx, cy, cz})
            if ((c == ct || measured) && !std::isfinite(t.rows(i, c)))
                failInput(name, atField(line, c + 1), t.columns[std::size_t(c)] + " is " + (std::isnan(t.rows(i, c)) ? "NaN" : "infinite"));
        if (ck >= 0) {
            const double k = t.rows(i, ck);
            if (!(k >= 0 && k < 1e6 && k == std::floor(k))) failInput(name, atField(line, ck + 1), "take is not a take index (0, 1, ...)");
            m.take[std::size_t(i)] = int(k);
            if (takes == Takes::one && t.rows(i, ck) != t.rows(0, ck))
                failInput(name, atField(line, ck + 1), "holds rows of several takes; give one take's motion");
        }
        if (cs >= 0) {
            const double s = t.rows(i, cs);
            if (s != 0 && s != 1) failInput(name, atField(line, cs + 1), "speaking must be 0 or 1");
            m.speaking[std::size_t(i)] = s != 0 ? 1 : 0;
        }
        m.time[std::size_t(i)] = t.rows(i, ct);
        if (measured) m.rotvec.col(i) << t.rows(i, cx), t.rows(i, cy), t.rows(i, cz);
        else m.rotvec.col(i).setZero();
        if (i > 0 && m.take[std::size_t(i)] == m.take[std::size_t(i - 1)] && m.time[std::size_t(i)] <= m.time[std::size_t(i - 1)])
            failInput(name, atField(line, ct + 1), "time " + sixDecimals(m.time[std::size_t(i)]) + " does not increase (previous row " +
                                                       sixDecimals(m.time[std::size_t(i - 1)]) + ")");
    }
    return m;
}

}  // namespace

MotionTrack parseMotionCsv(const std::string& text, const std::string& name, Takes takes) {
    return fromTable(parseCsv(text, name), name, takes);
}

MotionTrack readMotionCsv(const std::string& path, Takes takes) {
    if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".npy") == 0)
        failInput(path, "", "a head-motion track is read from CSV (.npy has no column names)");
    return fromTable(readCsv(path), path, takes);
}

void writeMotionCsv(const std::string& path, const MotionTrack& m) {
    Table t;
    t.columns = {"time", "rx", "ry", "rz"};
    if (m.hasValid) t.columns.push_back("valid");
    if (m.hasSpeaking) t.columns.push_back("speaking");
    if (m.hasTake) t.columns.push_back("take");
    const Eigen::Index n = m.frames();
    t.rows.resize(n, Eigen::Index(t.columns.size()));
    for (Eigen::Index i = 0; i < n; ++i) {
        t.rows(i, 0) = m.time[std::size_t(i)];
        t.rows.block(i, 1, 1, 3) = m.rotvec.col(i).transpose();
        Eigen::Index c = 4;
        if (m.hasValid) t.rows(i, c++) = m.valid[std::size_t(i)] ? 1 : 0;
        if (m.hasSpeaking) t.rows(i, c++) = m.speaking[std::size_t(i)] ? 1 : 0;
        if (m.hasTake) t.rows(i, c++) = m.take[std::size_t(i)];
    }
    writeTable(path, t);
}

MotionTrack rowsAt(const MotionTrack& m, const std::vector<Eigen::Index>& rows) {
    MotionTrack out;
    out.source = m.source;
    out.hasValid = m.hasValid;
    out.hasSpeaking = m.hasSpeaking;
    out.hasTake = m.hasTake;
    out.rotvec.resize(3, Eigen::Index(rows.size()));
    for (std::size_t j = 0; j < rows.size(); ++j) {
        const std::size_t i = std::size_t(rows[j]);
        out.time.push_back(m.time[i]);
        out.rotvec.col(Eigen::Index(j)) = m.rotvec.col(rows[j]);
        if (!m.valid.empty()) out.valid.push_back(m.valid[i]);
        if (!m.speaking.empty()) out.speaking.push_back(m.speaking[i]);
        if (!m.take.empty()) out.take.push_back(m.take[i]);
    }
    return out;
}

MotionTrack rowsOfTake(const MotionTrack& m, int take) {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < m.frames(); ++i)
        if (m.take[std::size_t(i)] == take) rows.push_back(i);
    return rowsAt(m, rows);
}

std::vector<int> takesOf(const MotionTrack& m) {
    std::vector<int> out;
    for (int k : m.take)
        if (out.empty() || (out.back() != k && std::find(out.begin(), out.end(), k) == out.end())) out.push_back(k);
    return out;
}

}  // namespace headmotion
