#include "sam/nn/runtime.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <exception>
#include <latch>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace sam::nn {

namespace {
std::atomic<int> g_threads{2};

// OpenBLAS (what LibTorch's BLAS calls reach on Debian) sizes its pool from OMP_NUM_THREADS or
// OPENBLAS_NUM_THREADS when it loads. Looked up at run time: another BLAS has no such calls.
using SetBlasThreads = void (*)(int);
using GetBlasThreads = int (*)();
SetBlasThreads blas_setter() { return reinterpret_cast<SetBlasThreads>(::dlsym(RTLD_DEFAULT, "openblas_set_num_threads")); }
GetBlasThreads blas_getter() { return reinterpret_cast<GetBlasThreads>(::dlsym(RTLD_DEFAULT, "openblas_get_num_threads")); }
}  // namespace

void set_threads(int threads) {
    g_threads = threads < 1 ? 2 : threads;
    at::set_num_threads(1);
    if (auto set = blas_setter()) set(1);
}

int threads() { return g_threads; }

int torch_threads() { return at::get_num_threads(); }

int blas_threads() {
    auto get = blas_getter();
    return get ? get() : 0;
}

namespace {
thread_local bool t_in_task = false;  // this thread is running a task of parallel_tasks
}

void parallel_tasks(std::size_t n, const std::function<void(std::size_t)>& task) {
    if (at::get_num_threads() != 1) set_threads(threads());  // a caller that never called set_threads
    // Inside a task that runs beside others (sam-read's batch reads maps side by side) the tasks
    // run in turn on this thread: the threads are already busy one level up.
    const std::size_t workers =
        t_in_task ? 1 : std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, threads())));
    std::vector<std::exception_ptr> errors(n);
    auto run_one = [&](std::size_t i) {
        const bool outer = t_in_task;
        t_in_task = t_in_task || workers > 1;  // one worker: the task may use the threads itself
        try {
            torch::NoGradGuard no_grad;
            task(i);
        } catch (...) {
            errors[i] = std::current_exception();
        }
        t_in_task = outer;
    };
    // Tasks are handed out in order to the caller and workers - 1 more threads; which thread
    // runs one does not change what it computes.
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (std::size_t i; (i = next++) < n;) run_one(i);
    };
    std::vector<std::thread> pool;
    if (workers > 1) {
        const auto helpers = static_cast<std::ptrdiff_t>(workers - 1);
        std::latch ready(helpers);
        try {
            for (std::ptrdiff_t w = 0; w < helpers; ++w)
                pool.emplace_back([&] {
                    // A new thread takes LibTorch's one-thread setting (and OpenMP's with it)
                    // here; all do so before any task runs, as it also resets oneDNN's cache.
                    at::init_num_threads();
                    ready.arrive_and_wait();
                    work();
                });
        } catch (const std::system_error&) {  // no more threads to be had: fewer do the work
            ready.count_down(helpers - static_cast<std::ptrdiff_t>(pool.size()));
        }
        ready.wait();
    }
    work();
    for (auto& t : pool) t.join();
    for (auto& e : errors)
        if (e) std::rethrow_exception(e);
}

void seed(std::uint64_t s) { torch::manual_seed(s); }

namespace {
cv::Mat to_rgb_float(const cv::Mat& img) {
    cv::Mat rgb;
    if (img.channels() == 1) cv::cvtColor(img, rgb, cv::COLOR_GRAY2RGB);
    else if (img.channels() == 3) cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
    else if (img.channels() == 4) cv::cvtColor(img, rgb, cv::COLOR_BGRA2RGB);
    else throw std::invalid_argument("image must have 1, 3 or 4 channels");
    cv::Mat f;
    rgb.convertTo(f, CV_32FC3, 1.0 / 255.0);
    return f;
}
}  // namespace

torch::Tensor image_to_tensor(const cv::Mat& bgr) {
    cv::Mat f = to_rgb_float(bgr);
    auto t = torch::from_blob(f.data, {f.rows, f.cols, 3}, torch::kFloat32);
    return t.permute({2, 0, 1}).unsqueeze(0).contiguous();
}

torch::Tensor patches_to_tensor(const std::vector<cv::Mat>& patches) {
    if (patches.empty()) return torch::empty({0, 3, 0, 0});
    const int h = patches[0].rows, w = patches[0].cols;
    auto out = torch::empty({static_cast<int64_t>(patches.size()), h, w, 3}, torch::kFloat32);
    for (std::size_t i = 0; i < patches.size(); ++i) {
        if (patches[i].rows != h || patches[i].cols != w)
            throw std::invalid_argument("patches_to_tensor: patches differ in size");
        cv::Mat f = to_rgb_float(patches[i]);
        std::memcpy(out[static_cast<int64_t>(i)].data_ptr<float>(), f.ptr<float>(), sizeof(float) * h * w * 3);
    }
    return out.permute({0, 3, 1, 2}).contiguous();
}

}  // namespace sam::nn
