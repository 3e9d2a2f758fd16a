// Figure: the recorded drawing, its text metrics and its replay on Cairo's PDF, SVG and image
// surfaces. Metrics are unhinted so a layout measured once is the same in every output.
#include "headmotion/plot.h"

#include "headmotion/error.h"
#include "headmotion/table.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <cstring>
#include <ostream>

namespace headmotion {
namespace {

constexpr double kMaxSide = 5000;

void checkSize(double w, double h, const std::string& what) {
    if (!(w >= 1 && w <= kMaxSide && h >= 1 && h <= kMaxSide))
        failInput(what, "", "size " + std::to_string(w) + " x " + std::to_string(h) + " pt is outside 1..5000 pt");
}

void setFont(cairo_t* cr, double size) {
    cairo_select_font_face(cr, figureStyle().font.c_str(), CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size);
    cairo_font_options_t* o = cairo_font_options_create();
    cairo_font_options_set_hint_metrics(o, CAIRO_HINT_METRICS_OFF);
    cairo_font_options_set_hint_style(o, CAIRO_HINT_STYLE_NONE);
    cairo_set_font_options(cr, o);
    cairo_font_options_destroy(o);
}

// A text run: plain, or a subscript ("_" then upper-case letters: the paper's M_CCCAE).
struct Run {
    std::string text;
    bool sub = false;
};
std::vector<Run> runsOf(const std::string& s) {
    std::vector<Run> runs;
    size_t i = 0, start = 0;
    while (i < s.size()) {
        if (s[i] == '_' && i + 1 < s.size() && std::isupper(static_cast<unsigned char>(s[i + 1]))) {
            size_t j = i + 1;
            while (j < s.size() && (std::isupper(static_cast<unsigned char>(s[j])) || std::isdigit(static_cast<unsigned char>(s[j])))) ++j;
            if (i > start) runs.push_back({s.substr(start, i - start), false});
            runs.push_back({s.substr(i + 1, j - i - 1), true});
            i = start = j;
        } else
            ++i;
    }
    if (start < s.size()) runs.push_back({s.substr(start), false});
    return runs;
}
constexpr double kSubScale = 0.72, kSubDrop = 0.22;

// One measuring context for the process; Cairo contexts are not shared across threads.
struct Measurer {
    std::mutex m;
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
    cairo_t* cr = cairo_create(surface);
};
Measurer& measurer() {
    static Measurer* m = new Measurer;  // never destroyed: used from static destructors' time too
    return *m;
}

double advance(cairo_t* cr, const std::string& s, double size) {
    double w = 0;
    for (const Run& r : runsOf(s)) {
        setFont(cr, r.sub ? size * kSubScale : size);
        cairo_text_extents_t e;
        cairo_text_extents(cr, r.text.c_str(), &e);
        w += e.x_advance;
    }
    return w;
}

struct LineMetrics {
    double ascent, descent;
};
LineMetrics metricsOf(cairo_t* cr, double size) {
    setFont(cr, size);
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    return {fe.ascent, fe.descent + size * kSubDrop * 0.5};
}

void setColour(cairo_t* cr, Rgb c, double alpha) { cairo_set_source_rgba(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0, alpha); }

// Draws the runs with the baseline starting at the current point.
void showRuns(cairo_t* cr, const std::string& s, double size) {
    for (const Run& r : runsOf(s)) {
        setFont(cr, r.sub ? size * kSubScale : size);
        if (r.sub) cairo_rel_move_to(cr, 0, size * kSubDrop);
        cairo_show_text(cr, r.text.c_str());
        if (r.sub) cairo_rel_move_to(cr, 0, -size * kSubDrop);
    }
}

void replay(cairo_t* cr, const Figure& f) {
    setColour(cr, kWhite, 1);
    cairo_paint(cr);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    for (const Figure::Op& op : f.ops()) {
        cairo_set_dash(cr, &op.dash, op.dash > 0 ? 1 : 0, 0);
        switch (op.kind) {
        case Figure::Op::FillRect:
            setColour(cr, op.colour, op.alpha);
            cairo_rectangle(cr, op.pts[0].x, op.pts[0].y, op.pts[1].x - op.pts[0].x, op.pts[1].y - op.pts[0].y);
            cairo_fill(cr);
            break;
        case Figure::Op::StrokeRect:
            setColour(cr, op.colour, 1);
            cairo_set_line_width(cr, op.width);
            cairo_rectangle(cr, op.pts[0].x, op.pts[0].y, op.pts[1].x - op.pts[0].x, op.pts[1].y - op.pts[0].y);
            cairo_stroke(cr);
            break;
        case Figure::Op::Polyline:
        case Figure::Op::FillPolygon:
            setColour(cr, op.colour, op.alpha);
            cairo_new_path(cr);
            for (size_t i = 0; i < op.pts.size(); ++i)
                if (i == 0) cairo_move_to(cr, op.pts[i].x, op.pts[i].y);
                else cairo_line_to(cr, op.pts[i].x, op.pts[i].y);
            if (op.kind == Figure::Op::FillPolygon) {
                cairo_close_path(cr);
                cairo_fill(cr);
            } else {
                cairo_set_line_width(cr, op.width);
                cairo_stroke(cr);
            }
            break;
        case Figure::Op::Circle:
            setColour(cr, op.colour, 1);
            cairo_new_path(cr);
            cairo_arc(cr, op.pts[0].x, op.pts[0].y, op.size, 0, 2 * M_PI);
            if (op.filled) cairo_fill(cr);
            else {
                cairo_set_line_width(cr, op.width);
                cairo_stroke(cr);
            }
            break;
        case Figure::Op::Text: {
            setColour(cr, op.colour, 1);
            const LineMetrics lm = metricsOf(cr, op.size);
            cairo_save(cr);
            cairo_new_path(cr);
            if (op.vertical) {
                // The rotated box's top-left is pts[0]; the baseline runs upwards at x + ascent.
                cairo_translate(cr, op.pts[0].x + lm.ascent, op.pts[0].y + op.width);
                cairo_rotate(cr, -M_PI / 2);
                cairo_move_to(cr, 0, 0);
            } else
                cairo_move_to(cr, op.pts[0].x, op.pts[0].y + lm.ascent);
            showRuns(cr, op.text, op.size);
            cairo_restore(cr);
            break;
        }
        case Figure::Op::Clip:
            cairo_save(cr);
            cairo_rectangle(cr, op.pts[0].x, op.pts[0].y, op.pts[1].x - op.pts[0].x, op.pts[1].y - op.pts[0].y);
            cairo_clip(cr);
            break;
        case Figure::Op::Unclip:
            cairo_restore(cr);
            break;
        }
    }
}

cairo_status_t appendTo(void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
}

enum class Format { Pdf, Svg, Png };

std::string encode(const Figure& f, Format format) {
    std::string bytes;
    cairo_surface_t* s = nullptr;
    if (format == Format::Pdf) {
        s = cairo_pdf_surface_create_for_stream(appendTo, &bytes, f.width(), f.height());
        // No creation date: the bytes depend on the drawing alone.
        cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_CREATE_DATE, "");
        cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_CREATOR, "headmotion");
    } else if (format == Format::Svg)
        s = cairo_svg_surface_create_for_stream(appendTo, &bytes, f.width(), f.height());
    else {
        const int w = int(std::ceil(f.width() * kPngPixelsPerPoint)), h = int(std::ceil(f.height() * kPngPixelsPerPoint));
        s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    }
    cairo_t* cr = cairo_create(s);
    if (format == Format::Png) cairo_scale(cr, kPngPixelsPerPoint, kPngPixelsPerPoint);
    replay(cr, f);
    cairo_destroy(cr);
    if (format == Format::Png) cairo_surface_write_to_png_stream(s, appendTo, &bytes);
    cairo_surface_finish(s);
    const cairo_status_t status = cairo_surface_status(s);
    cairo_surface_destroy(s);
    if (status != CAIRO_STATUS_SUCCESS) throw std::runtime_error(std::string("cairo: ") + cairo_status_to_string(status));
    if (format == Format::Svg) {
        // Cairo numbers SVG surfaces per process; number them per file so the bytes do not
        // depend on how many figures were written before.
        static const std::regex id("surface[0-9]+");
        std::map<std::string, int> renumbered;
        std::string out;
        auto it = std::sregex_iterator(bytes.begin(), bytes.end(), id);
        size_t last = 0;
        for (; it != std::sregex_iterator(); ++it) {
            out.append(bytes, last, size_t(it->position()) - last);
            auto [entry, fresh] = renumbered.emplace(it->str(), int(renumbered.size()) + 1);
            out += "surface" + std::to_string(entry->second);
            last = size_t(it->position() + it->length());
        }
        out.append(bytes, last, std::string::npos);
        bytes = std::move(out);
    }
    return bytes;
}

}  // namespace

const FigureStyle& figureStyle() {
    static const FigureStyle style;
    return style;
}

double figureTextWidth(const std::string& s, double size) {
    Measurer& m = measurer();
    std::lock_guard<std::mutex> lock(m.m);
    return advance(m.cr, s, size);
}

double figureLineHeight(double size) {
    Measurer& m = measurer();
    std::lock_guard<std::mutex> lock(m.m);
    const LineMetrics lm = metricsOf(m.cr, size);
    return lm.ascent + lm.descent;
}

namespace {
Figure::Op makeOp(Figure::Op::Kind kind, std::vector<Point> pts, Rgb colour, double alpha = 1) {
    Figure::Op op{};
    op.kind = kind;
    op.pts = std::move(pts);
    op.colour = colour;
    op.alpha = alpha;
    return op;
}
}  // namespace

Figure::Figure(double width, double height) : width_(width), height_(height) { checkSize(width, height, "figure"); }

void Figure::fillRect(const Box& b, Rgb c, double alpha) {
    ops_.push_back(makeOp(Op::FillRect, {{b.x0, b.y0}, {b.x1, b.y1}}, c, alpha));
}
void Figure::strokeRect(const Box& b, Rgb c, double lineWidth) {
    Op op = makeOp(Op::StrokeRect, {{b.x0, b.y0}, {b.x1, b.y1}}, c);
    op.width = lineWidth;
    ops_.push_back(op);
}
void Figure::polyline(const std::vector<Point>& pts, Rgb c, double lineWidth, double dash) {
    if (pts.size() < 2) return;
    Op op = makeOp(Op::Polyline, pts, c);
    op.width = lineWidth;
    op.dash = dash;
    ops_.push_back(std::move(op));
}
void Figure::fillPolygon(const std::vector<Point>& pts, Rgb c, double alpha) {
    if (pts.size() < 3) return;
    ops_.push_back(makeOp(Op::FillPolygon, pts, c, alpha));
}
void Figure::circle(Point centre, double radius, Rgb c, bool filled, double lineWidth) {
    Op op = makeOp(Op::Circle, {centre}, c);
    op.size = radius;
    op.filled = filled;
    op.width = lineWidth;
    ops_.push_back(op);
}
Box Figure::text(const std::string& s, double x, double y, double size, TextRole role, Rgb c, bool vertical) {
    const double w = figureTextWidth(s, size), h = figureLineHeight(size);
    Op op = makeOp(Op::Text, {{x, y}}, c);
    op.text = s;
    op.size = size;
    op.vertical = vertical;
    op.width = w;  // the advance, so the replay can place a vertical run's start
    ops_.push_back(op);
    const Box box = vertical ? Box{x, y, x + h, y + w} : Box{x, y, x + w, y + h};
    texts_.push_back({s, box, size, vertical, role});
    return box;
}
void Figure::clip(const Box& b) { ops_.push_back(makeOp(Op::Clip, {{b.x0, b.y0}, {b.x1, b.y1}}, kBlack)); }
void Figure::unclip() { ops_.push_back(makeOp(Op::Unclip, {}, kBlack)); }

void Figure::place(const Figure& other, double x, double y) {
    for (Op op : other.ops_) {
        for (Point& p : op.pts) p.x += x, p.y += y;
        ops_.push_back(std::move(op));
    }
    auto shift = [x, y](Box b) { return Box{b.x0 + x, b.y0 + y, b.x1 + x, b.y1 + y}; };
    for (TextItem t : other.texts_) {
        t.box = shift(t.box);
        texts_.push_back(std::move(t));
    }
    for (const Box& b : other.legends) legends.push_back(shift(b));
    for (auto pts : other.dataPoints) {
        for (Point& p : pts) p.x += x, p.y += y;
        dataPoints.push_back(std::move(pts));
    }
}

Figure gridOf(const std::vector<Figure>& panels, int columns, double gap) {
    if (panels.empty()) failInput("figure grid", "", "no panels");
    if (columns < 1) failInput("figure grid", "", "needs at least one column");
    gap = std::max(gap, 0.0);
    const size_t cols = std::min(panels.size(), size_t(columns));
    std::vector<double> colWidth(cols, 0), rowHeight((panels.size() + cols - 1) / cols, 0);
    for (size_t i = 0; i < panels.size(); ++i) {
        colWidth[i % cols] = std::max(colWidth[i % cols], panels[i].width());
        rowHeight[i / cols] = std::max(rowHeight[i / cols], panels[i].height());
    }
    double w = gap * double(cols - 1), h = gap * double(rowHeight.size() - 1);
    for (double c : colWidth) w += c;
    for (double r : rowHeight) h += r;
    checkSize(w, h, "figure grid");
    Figure out(w, h);
    double y = 0;
    for (size_t row = 0; row < rowHeight.size(); ++row) {
        double x = 0;
        for (size_t c = 0; c < cols && row * cols + c < panels.size(); ++c) {
            out.place(panels[row * cols + c], x, y);
            x += colWidth[c] + gap;
        }
        y += rowHeight[row] + gap;
    }
    return out;
}

Figure sideBySide(const std::vector<Figure>& panels, double gap) {
    return gridOf(panels, int(std::max<size_t>(panels.size(), 1)), gap);
}

Rgb RgbImage::at(int x, int y) const {
    const uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
    return {p[0], p[1], p[2]};
}

RgbImage rasterize(const Figure& f, double pixelsPerPoint) {
    RgbImage img;
    img.width = int(std::ceil(f.width() * pixelsPerPoint));
    img.height = int(std::ceil(f.height() * pixelsPerPoint));
    cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, img.width, img.height);
    cairo_t* cr = cairo_create(s);
    cairo_scale(cr, pixelsPerPoint, pixelsPerPoint);
    replay(cr, f);
    cairo_destroy(cr);
    cairo_surface_flush(s);
    const unsigned char* data = cairo_image_surface_get_data(s);
    const int stride = cairo_image_surface_get_stride(s);
    img.rgb.resize(size_t(img.width) * img.height * 3);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            uint32_t px;
            std::memcpy(&px, data + size_t(y) * stride + size_t(x) * 4, 4);
            uint8_t* o = &img.rgb[(size_t(y) * img.width + x) * 3];
            o[0] = uint8_t(px >> 16), o[1] = uint8_t(px >> 8), o[2] = uint8_t(px);
        }
    cairo_surface_destroy(s);
    return img;
}

std::vector<std::string> figureFiles(const std::string& stem) { return {stem + ".pdf", stem + ".svg", stem + ".png"}; }

void writeFigure(const std::string& stem, const Figure& f) {
    const std::vector<std::string> files = figureFiles(stem);
    const Format formats[3] = {Format::Pdf, Format::Svg, Format::Png};
    // Encode all three first, so a drawing that cannot be encoded replaces none of them.
    std::string bytes[3];
    for (int i = 0; i < 3; ++i) {
        try {
            bytes[i] = encode(f, formats[i]);
        } catch (const std::exception& e) {
            failInput(files[size_t(i)], "", e.what());
        }
    }
    for (int i = 0; i < 3; ++i)
        writeFileAtomically(files[size_t(i)], [&](std::ostream& o) { o.write(bytes[i].data(), std::streamsize(bytes[i].size())); });
}

}  // namespace headmotion
