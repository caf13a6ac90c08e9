#include "sam/nodes/predict.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/nn/runtime.hpp"

namespace sam::nodes {

ScaledMap scale_map(const cv::Mat& image, double scale) {
    if (image.empty()) throw std::invalid_argument("empty map image");
    cv::Mat bgr;
    if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    else if (image.channels() == 4) cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
    else bgr = image;
    ScaledMap m;
    if (scale == 1.0) {
        m.image = bgr;
        return m;
    }
    const int w = std::max(1, static_cast<int>(std::lround(bgr.cols * scale)));
    const int h = std::max(1, static_cast<int>(std::lround(bgr.rows * scale)));
    cv::resize(bgr, m.image, cv::Size(w, h), 0, 0, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    m.sx = static_cast<double>(w) / bgr.cols;
    m.sy = static_cast<double>(h) / bgr.rows;
    return m;
}

namespace {

int grid_count(int size, double step) { return static_cast<int>(std::floor((size - 1) / step)) + 1; }

ScoreGrid empty_grid(const cv::Mat& image, double step) {
    ScoreGrid g;
    g.step = step;
    g.cols = grid_count(image.cols, step);
    g.rows = grid_count(image.rows, step);
    g.scores.assign(static_cast<std::size_t>(g.cols) * g.rows, 0.0f);
    return g;
}

// The fine logit lattice of one view of the scaled map: cell (J, I) is the patch centred on
// scaled pixel (I fs, J fs).
struct Lattice {
    std::vector<float> fine;
    int fw = 0, fh = 0, fs = 1;
    double at(std::size_t j, std::size_t i) const { return fine[j * static_cast<std::size_t>(fw) + i]; }
    // Bilinear at scaled position (x, y), clamped to the lattice.
    double sample(double x, double y) const {
        const double u = std::clamp(x / fs, 0.0, fw - 1.0), v = std::clamp(y / fs, 0.0, fh - 1.0);
        const int i0 = std::min(static_cast<int>(u), std::max(0, fw - 2));
        const int j0 = std::min(static_cast<int>(v), std::max(0, fh - 2));
        const int i1 = std::min(i0 + 1, fw - 1), j1 = std::min(j0 + 1, fh - 1);
        const double a = u - i0, b = v - j0;
        return (1 - a) * (1 - b) * at(j0, i0) + a * (1 - b) * at(j0, i1) + (1 - a) * b * at(j1, i0) + a * b * at(j1, i1);
    }
};

// View k of the dihedral group: bit 0 mirrors x, bit 1 mirrors y, bit 2 transposes (after the
// mirrors). Returns the transformed image; view_point maps an original scaled position into it.
cv::Mat view_image(const cv::Mat& scaled, int k) {
    if (k == 0) return scaled;
    cv::Mat v;  // never flip into `scaled`: at scale 1 it is the caller's image
    if ((k & 3) != 0) cv::flip(scaled, v, (k & 3) == 1 ? 1 : (k & 3) == 2 ? 0 : -1);
    else v = scaled;
    if (k & 4) {
        cv::Mat t;
        cv::transpose(v, t);
        v = t;
    }
    return v;
}
cv::Point2d view_point(cv::Point2d q, int k, int w, int h) {
    if (k & 1) q.x = w - 1 - q.x;
    if (k & 2) q.y = h - 1 - q.y;
    if (k & 4) std::swap(q.x, q.y);
    return q;
}

// The fine logit lattices of views 0 .. views-1 of the scaled map. The views x f x f passes are
// independent forward passes, run side by side (nn::parallel_tasks): each on one thread, so the
// logits do not depend on the thread count.
std::vector<Lattice> dense_lattices(const cv::Mat& scaled, NodeModel& model, int refine, bool exact, int views) {
    const int pad = (model.net->options().patch_size - 1) / 2;
    const int s = model.net->stride();
    // Shift-and-stitch: f passes per axis, each over the map shifted by fs = s / f pixels,
    // interleave into a lattice of step fs (f must divide s).
    int f = exact ? s : std::clamp(refine, 1, s);
    while (s % f != 0) --f;
    const int fs = s / f;
    const std::size_t per_view = static_cast<std::size_t>(f) * f;
    std::vector<torch::Tensor> passes(static_cast<std::size_t>(views) * per_view);
    nn::parallel_tasks(passes.size(), [&](std::size_t t) {
        const int k = static_cast<int>(t / per_view);
        const int b = static_cast<int>(t % per_view) / f, a = static_cast<int>(t % per_view) % f;
        // Left/top padding pad - k: cell (j, i) is the patch centred on scaled pixel
        // (s j + b fs, s i + a fs); one extra cell beyond the map for interpolation.
        cv::Mat padded;
        cv::copyMakeBorder(view_image(scaled, k), padded, pad - b * fs, pad + s, pad - a * fs, pad + s, cv::BORDER_CONSTANT,
                           cv::Scalar::all(0));
        passes[t] = model.net->dense(nn::image_to_tensor(padded)).contiguous();
    });
    std::vector<Lattice> out(static_cast<std::size_t>(views));
    for (int k = 0; k < views; ++k) {
        const torch::Tensor* view_passes = &passes[static_cast<std::size_t>(k) * per_view];
        int lh = 1 << 30, lw = 1 << 30;
        for (std::size_t q = 0; q < per_view; ++q) {
            lh = std::min(lh, static_cast<int>(view_passes[q].size(0)));
            lw = std::min(lw, static_cast<int>(view_passes[q].size(1)));
        }
        Lattice& l = out[static_cast<std::size_t>(k)];
        l.fs = fs;
        l.fh = lh * f;
        l.fw = lw * f;
        l.fine.resize(static_cast<std::size_t>(l.fh) * l.fw);
        for (int b = 0; b < f; ++b)
            for (int a = 0; a < f; ++a) {
                const auto& t = view_passes[static_cast<std::size_t>(b * f + a)];
                const float* src = t.data_ptr<float>();
                const int w = static_cast<int>(t.size(1));
                for (int j = 0; j < lh; ++j)
                    for (int i = 0; i < lw; ++i)
                        l.fine[static_cast<std::size_t>(j * f + b) * l.fw + i * f + a] = src[j * w + i];
            }
    }
    return out;
}

ScoreGrid score_dense(const cv::Mat& image, NodeModel& model, double step, int refine, bool exact, int views) {
    const ScaledMap map = scale_map(image, model.params.input_scale);
    ScoreGrid g = empty_grid(image, step);
    if (exact) {  // fs = 1: lattice cell (j, i) is the patch centred on scaled pixel (i, j)
        const Lattice l = std::move(dense_lattices(map.image, model, refine, true, 1).front());
        for (int r = 0; r < g.rows; ++r)
            for (int c = 0; c < g.cols; ++c) {
                const cv::Point2d q = map.to_scaled(c * step, r * step);
                const int x = std::clamp(static_cast<int>(std::lround(q.x)), 0, std::min(map.image.cols, l.fw) - 1);
                const int y = std::clamp(static_cast<int>(std::lround(q.y)), 0, std::min(map.image.rows, l.fh) - 1);
                const double z = l.at(static_cast<std::size_t>(y), static_cast<std::size_t>(x));
                g.scores[static_cast<std::size_t>(r) * g.cols + c] = static_cast<float>(1.0 / (1.0 + std::exp(-z)));
            }
        return g;
    }
    // Test-time views: the mean logit over the first `views` dihedral transforms of the map
    // (phi_node is trained under flips and rotations, so each view is an equally valid read).
    std::vector<double> sum(g.scores.size(), 0.0);
    const std::vector<Lattice> lattices = dense_lattices(map.image, model, refine, false, views);
    for (int k = 0; k < views; ++k) {
        const Lattice& l = lattices[static_cast<std::size_t>(k)];
        for (int r = 0; r < g.rows; ++r)
            for (int c = 0; c < g.cols; ++c) {
                const cv::Point2d q = view_point(map.to_scaled(c * step, r * step), k, map.image.cols, map.image.rows);
                sum[static_cast<std::size_t>(r) * g.cols + c] += l.sample(q.x, q.y);
            }
    }
    for (std::size_t i = 0; i < sum.size(); ++i)
        g.scores[i] = static_cast<float>(1.0 / (1.0 + std::exp(-sum[i] / views)));
    return g;
}

ScoreGrid score_per_patch(const cv::Mat& image, NodeModel& model, double step, int batch) {
    const ScaledMap map = scale_map(image, model.params.input_scale);
    const int p = model.net->options().patch_size;
    const int pad = (p - 1) / 2;
    cv::Mat padded;
    cv::copyMakeBorder(map.image, padded, pad, pad + 1, pad, pad + 1, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    ScoreGrid g = empty_grid(image, step);
    // Batches of `batch` grid points in grid order, scored side by side (nn::parallel_tasks): the
    // batches do not depend on the thread count, so neither do the scores.
    const std::size_t n = g.scores.size(), per = static_cast<std::size_t>(batch);
    nn::parallel_tasks((n + per - 1) / per, [&](std::size_t t) {
        std::vector<cv::Mat> patches;
        for (std::size_t k = t * per; k < std::min(n, (t + 1) * per); ++k) {
            const int r = static_cast<int>(k / static_cast<std::size_t>(g.cols)), c = static_cast<int>(k % static_cast<std::size_t>(g.cols));
            const cv::Point2d q = map.to_scaled(c * step, r * step);
            const int x = std::clamp(static_cast<int>(std::lround(q.x)), 0, map.image.cols - 1);
            const int y = std::clamp(static_cast<int>(std::lround(q.y)), 0, map.image.rows - 1);
            patches.push_back(padded(cv::Rect(x, y, p, p)));
        }
        auto out = torch::sigmoid(model.net->forward(nn::patches_to_tensor(patches))).contiguous();
        const float* o = out.data_ptr<float>();
        for (std::size_t i = 0; i < patches.size(); ++i) g.scores[t * per + i] = o[i];
    });
    return g;
}


}  // namespace

ScoreGrid score_grid(const cv::Mat& image, NodeModel& model, double grid_step, ScoringMode mode, int batch, int refine,
                     int views) {
    if (image.empty()) throw std::invalid_argument("empty map image");
    if (grid_step <= 0) throw std::invalid_argument("grid step must be positive");
    if (views == 0) views = model.params.views;
    if (!NodeModelParams::valid_views(views))
        throw std::invalid_argument("views must be 1, 2, 4 or 8 (got " + std::to_string(views) + ")");
    model.net->eval();
    switch (mode) {
        case ScoringMode::dense: return score_dense(image, model, grid_step, refine, false, views);
        case ScoringMode::dense_exact: return score_dense(image, model, grid_step, refine, true, 1);
        case ScoringMode::per_patch: break;
    }
    return score_per_patch(image, model, grid_step, std::max(1, batch));
}

std::vector<ScoredPoint> grow_compact_clusters(const ScoreGrid& grid, const ClusterOptions& options) {
    std::vector<int> survivors;
    for (int k = 0; k < grid.cols * grid.rows; ++k)
        if (grid.scores[static_cast<std::size_t>(k)] > options.threshold) survivors.push_back(k);
    std::stable_sort(survivors.begin(), survivors.end(),
                     [&](int a, int b) { return grid.scores[static_cast<std::size_t>(a)] > grid.scores[static_cast<std::size_t>(b)]; });
    std::vector<int> owner(grid.scores.size(), -1);
    const double step = grid.step, half = step / 2;
    const double r2 = options.radius * options.radius;
    std::vector<ScoredPoint> out;
    int cluster = 0;
    for (int seed : survivors) {
        if (owner[static_cast<std::size_t>(seed)] >= 0) continue;
        const int sc = seed % grid.cols, sr = seed / grid.cols;
        owner[static_cast<std::size_t>(seed)] = cluster;
        // The cluster's convex hull (of its cells' corners), updated incrementally: the hull of
        // the hull plus a new cell equals the hull of all cells.
        std::vector<cv::Point2f> hull;
        auto cell_corners = [&](int c, int r) {
            std::vector<cv::Point2f> out;
            for (int k = 0; k < 4; ++k)
                out.emplace_back(static_cast<float>(c * step + (k & 1 ? half : -half)),
                                 static_cast<float>(r * step + (k & 2 ? half : -half)));
            return out;
        };
        hull = cell_corners(sc, sr);
        double area_hull = step * step;
        int members = 1;
        std::vector<int> frontier{seed};
        for (std::size_t f = 0; f < frontier.size(); ++f) {
            const int fc = frontier[f] % grid.cols, fr = frontier[f] / grid.cols;
            for (int dr = -1; dr <= 1; ++dr)
                for (int dc = -1; dc <= 1; ++dc) {
                    const int c = fc + dc, r = fr + dr;
                    if ((dc == 0 && dr == 0) || c < 0 || r < 0 || c >= grid.cols || r >= grid.rows) continue;
                    const int k = r * grid.cols + c;
                    if (owner[static_cast<std::size_t>(k)] >= 0 || grid.scores[static_cast<std::size_t>(k)] <= options.threshold) continue;
                    const double dx = (c - sc) * step, dy = (r - sr) * step;
                    if (dx * dx + dy * dy > r2) continue;
                    auto corners = cell_corners(c, r);
                    bool inside = true;
                    for (const auto& q : corners)
                        if (cv::pointPolygonTest(hull, q, false) < 0) inside = false;
                    std::vector<cv::Point2f> grown = hull;
                    double area = area_hull;
                    if (!inside) {
                        grown.insert(grown.end(), corners.begin(), corners.end());
                        std::vector<cv::Point2f> h;
                        cv::convexHull(grown, h);
                        grown = std::move(h);
                        area = cv::contourArea(grown);
                    }
                    if ((members + 1) * step * step < options.min_convexity * area) continue;
                    hull = std::move(grown);
                    area_hull = area;
                    owner[static_cast<std::size_t>(k)] = cluster;
                    ++members;
                    frontier.push_back(k);
                }
        }
        ++cluster;
        if (members < options.min_size) continue;
        out.push_back({sc * step, sr * step, grid.scores[static_cast<std::size_t>(seed)], members});
    }
    return out;
}

std::vector<ScoredPoint> predict_changepoints(const cv::Mat& image, NodeModel& model, const NodeOptions& options,
                                              ScoreGrid* grid_out) {
    const auto& p = model.params;
    const double step = options.grid_step > 0 ? options.grid_step : p.grid_step;
    ScoreGrid local;
    ScoreGrid& grid = grid_out ? *grid_out : local;
    grid = score_grid(image, model, step, options.mode, options.batch, options.refine, options.views);
    ClusterOptions c;
    c.threshold = options.threshold >= 0 ? options.threshold : p.threshold;
    c.radius = options.cluster_radius >= 0 ? options.cluster_radius : p.cluster_radius;
    c.min_convexity = options.min_convexity >= 0 ? options.min_convexity : p.min_convexity;
    c.min_size = options.min_cluster_size;
    return grow_compact_clusters(grid, c);
}

cv::Mat score_heatmap(const cv::Mat& image, const ScoreGrid& grid, double threshold) {
    if (image.empty() || grid.cols == 0 || grid.rows == 0) throw std::invalid_argument("score_heatmap: empty image or grid");
    cv::Mat grey, base;
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    grey.convertTo(grey, CV_8U, 0.5, 127.5);  // washed out, so that the scores stand out
    cv::cvtColor(grey, base, cv::COLOR_GRAY2BGR);
    // Grid point (c, r) sits at pixel (c step, r step): resample with that geometry.
    const cv::Mat scores(grid.rows, grid.cols, CV_32F, const_cast<float*>(grid.scores.data()));
    cv::Mat map_x(image.rows, image.cols, CV_32F), map_y(image.rows, image.cols, CV_32F);
    for (int y = 0; y < image.rows; ++y)
        for (int x = 0; x < image.cols; ++x) {
            map_x.at<float>(y, x) = static_cast<float>(x / grid.step);
            map_y.at<float>(y, x) = static_cast<float>(y / grid.step);
        }
    cv::Mat up;
    cv::remap(scores, up, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::Mat up8, colour;
    up.convertTo(up8, CV_8U, 255.0);
    cv::applyColorMap(up8, colour, cv::COLORMAP_VIRIDIS);
    cv::Mat out(image.size(), CV_8UC3);
    for (int y = 0; y < image.rows; ++y)
        for (int x = 0; x < image.cols; ++x) {
            const float a = std::clamp(up.at<float>(y, x), 0.0f, 1.0f) * 0.85f;
            const auto& b = base.at<cv::Vec3b>(y, x);
            const auto& c = colour.at<cv::Vec3b>(y, x);
            for (int k = 0; k < 3; ++k) out.at<cv::Vec3b>(y, x)[k] = cv::saturate_cast<uchar>((1 - a) * b[k] + a * c[k]);
        }
    cv::Mat above = up >= threshold;
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(above, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(out, contours, -1, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
    return out;
}

Sam make_node_sam(const std::vector<ScoredPoint>& changepoints, const std::vector<cv::Point2d>& destinations,
                  int image_width, int image_height, const std::string& map_type) {
    Sam sam;
    sam.props().image_width = image_width;
    sam.props().image_height = image_height;
    sam.props().map_type = map_type;
    for (std::size_t i = 0; i < changepoints.size(); ++i) {
        NodeProps n;
        n.id = "c" + std::to_string(i);
        n.kind = NodeKind::changepoint;
        n.x = changepoints[i].x;
        n.y = changepoints[i].y;
        n.score = changepoints[i].score;
        sam.add_node(std::move(n));
    }
    for (std::size_t i = 0; i < destinations.size(); ++i)
        sam.add_node(NodeKind::destination, destinations[i].x, destinations[i].y, "d" + std::to_string(i));
    return sam;
}

}  // namespace sam::nodes
