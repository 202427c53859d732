// What every dao tool does with its command line (the tools' contract: README.md, docs/ARCHITECTURE.md): --help prints the usage
// and exits 0; a usage error prints one line "error: ... (see --help)" and exits 2.
#pragma once

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "dao/prepared_scene.h"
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

/// The per-receiver tau's options, the same in every tool that walks the hierarchy:
/// --dark-threshold, --dark-from, --dark-to (OcclusionSettings::darkThreshold; checked by
/// checkDarkThreshold). `suffix` ends each help text (", for every row").
inline void addDarkThresholdOptions(CLI::App& app, float& threshold, float& from, float& to, const std::string& suffix = "") {
    app.add_option("--dark-threshold", threshold,
                   "tau for receivers that are dark somewhere in the clip (their largest 1 - accessibility over " +
                       std::to_string(kDarknessPoses) + " poses of it, taken once): a receiver at most --dark-from dark walks "
                       "with --threshold, one at least --dark-to dark with this, one between with a mix (0 = off)" + suffix)
        ->capture_default_str();
    app.add_option("--dark-from", from, "the darkness where --dark-threshold's ramp starts" + suffix)->capture_default_str();
    app.add_option("--dark-to", to, "the darkness where --dark-threshold's ramp ends" + suffix)->capture_default_str();
}

}  // namespace dao::tool
