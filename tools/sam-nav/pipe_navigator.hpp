// Drives `sam-nav run` as a child process through pipes, as a robot would: binary frames to its
// stdin, one status line back per frame. Used by `sam-nav sim --pipe` (and its end-to-end test).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include <sys/types.h>

#include "sam/graph/sam.hpp"
#include "sam/sim/episode.hpp"

namespace sam::navtool {

class PipeNavigator {
public:
    // Writes the SAM to a temporary file and starts `exe run ...` on it. Throws sam::Error.
    PipeNavigator(const std::string& exe, const Sam& sam, EdgeId start, const std::vector<NodeId>& goals,
                  const std::string& model, const std::string& localiser, double near_threshold);
    ~PipeNavigator();
    PipeNavigator(const PipeNavigator&) = delete;
    PipeNavigator& operator=(const PipeNavigator&) = delete;

    // The policy: sends the frame, returns the command of its status line.
    sim::Policy policy();

private:
    nav::Command exchange(const nav::Frame& frame);
    void close_child();

    const Sam& m_sam;
    std::string m_dir;
    pid_t m_pid = -1;
    int m_to = -1;
    std::FILE* m_from = nullptr;
};

}  // namespace sam::navtool
