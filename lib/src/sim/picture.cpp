#include "sam/sim/picture.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "sam/io/image.hpp"

namespace sam::sim {

cv::Mat draw_episode(const SimWorld& world, const Sam& truth, const Route& route, const Trace* trace,
                     const PictureOptions& options) {
    const double scale = options.pixels_per_metre * world.resolution();  // picture px per grid cell
    cv::Mat occ;
    cv::resize(world.occupancy(), occ, cv::Size(), scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_NEAREST);
    cv::flip(occ, occ, 0);  // grid row 0 is south
    cv::Mat img(occ.size(), CV_8UC3);
    img.setTo(cv::Scalar(70, 70, 70));
    img.setTo(cv::Scalar(245, 245, 245), occ > 127);
    const double ppm = options.pixels_per_metre;
    auto px = [&](const Vec2& p) {
        return cv::Point(static_cast<int>(std::lround((p.x() - world.grid_x0()) * ppm)),
                         static_cast<int>(std::lround(img.rows - (p.y() - world.grid_y0()) * ppm)));
    };
    auto pose_px = [&](const Pose& p) { return px(Vec2(p.x, p.y)); };
    const int thick = std::max(1, static_cast<int>(std::lround(ppm / 8)));
    for (auto e : route.edges)
        cv::line(img, px(node_position(truth, truth.source(e))), px(node_position(truth, truth.target(e))),
                 cv::Scalar(220, 120, 40), thick, cv::LINE_AA);
    for (std::size_t k = 0; k < route.nodes.size(); ++k) {
        const auto v = route.nodes[k];
        const bool goal = std::find(route.goals.begin(), route.goals.end(), v) != route.goals.end();
        cv::circle(img, px(node_position(truth, v)), goal ? 3 * thick + 2 : 2 * thick, cv::Scalar(200, 90, 20), cv::FILLED,
                   cv::LINE_AA);
        if (options.node_labels)
            cv::putText(img, std::to_string(k), px(node_position(truth, v)) + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX,
                        0.4, cv::Scalar(120, 40, 0), 1, cv::LINE_AA);
    }
    if (!route.nodes.empty())
        cv::circle(img, px(node_position(truth, route.nodes.front())), 3 * thick + 3, cv::Scalar(40, 170, 40), thick,
                   cv::LINE_AA);
    if (trace) {
        bool failed = false;
        for (std::size_t i = 1; i < trace->steps.size(); ++i) {
            const auto& a = trace->steps[i - 1];
            const auto& b = trace->steps[i];
            if (a.event.find("failure") != std::string::npos) failed = true;
            const bool jump = std::hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y) > 1.0;  // operator move
            if (!jump)
                cv::line(img, pose_px(a.pose), pose_px(b.pose), failed ? cv::Scalar(40, 40, 220) : cv::Scalar(40, 160, 40),
                         thick, cv::LINE_AA);
        }
        const int s = 3 * thick + 3;
        for (const auto& f : trace->failures) {
            const cv::Point c = pose_px(f);
            cv::line(img, c + cv::Point(-s, -s), c + cv::Point(s, s), cv::Scalar(0, 0, 230), thick + 1, cv::LINE_AA);
            cv::line(img, c + cv::Point(-s, s), c + cv::Point(s, -s), cv::Scalar(0, 0, 230), thick + 1, cv::LINE_AA);
        }
    }
    return img;
}

void write_episode_picture(const std::string& path, const SimWorld& world, const Sam& truth, const Route& route,
                           const Trace* trace, const PictureOptions& options) {
    io::write_image(draw_episode(world, truth, route, trace, options), path, true);
}

}  // namespace sam::sim
