// What every dao tool does with its command line (the tools' contract: README.md, docs/ARCHITECTURE.md): --help prints the usage
// and exits 0; a usage error prints one line "error: ... (see --help)" and exits 2.
#pragma once

#include <cstdio>
#include <optional>

#include <CLI/CLI.hpp>

#include "tool.h"

namespace dao::tool {

/// Parses argv into `app`. Returns the exit code when the tool is done (help shown, or a usage
/// error reported), nothing when it should go on.
inline std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "error: %s (see --help)\n", e.what());
        return kUsage;
    }
    return std::nullopt;
}

/// --allow-external-files, the same in every tool that opens a model (docs/RELIABILITY.md, "Threat
/// model"): by default a model reads no file outside its own folder.
inline void addAllowExternalFiles(CLI::App& app, bool& allow) {
    app.add_flag("--allow-external-files", allow,
                 "let the model's buffer and image URIs name files outside its folder (absolute paths, ../): only for "
                 "models you trust");
}

/// The hierarchy build's options, the same in every tool that builds one: --cluster-size and
/// --normal-threshold (checked by checkHierarchy).
inline void addHierarchyOptions(CLI::App& app, HierarchySettings& h) {
    app.add_option("--cluster-size", h.childrenPerCluster, "k: children per cluster")->capture_default_str();
    app.add_option("--normal-threshold", h.normalThreshold, "delta: n . n_ref > delta joins a cluster")
        ->capture_default_str();
}

}  // namespace dao::tool
