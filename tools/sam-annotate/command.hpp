// One class per sam-annotate subcommand (osmium-tool style): setup() binds options, run()
// does the work through the library and returns the exit code.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace sam::annotate {

class Command {
public:
    virtual ~Command() = default;
    virtual const char* name() const = 0;
    virtual const char* description() const = 0;
    virtual void setup(CLI::App& app) = 0;
    virtual int run() = 0;
};

// Output options shared by the commands that write a file.
struct OutputOptions {
    std::string output = "-";
    bool overwrite = false;
    void add(CLI::App& app, const char* what);
    // Before any work: the output may be written (cli::require_new_output; exit 1 otherwise).
    void check() const;
};

// Every subcommand, in the order of the help text (commands.cpp).
std::vector<std::unique_ptr<Command>> all_commands();

}  // namespace sam::annotate
