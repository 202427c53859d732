// The one way dao writes an output file: whole or not at all (io.h).
#include <cstdio>
#include <fstream>

#include "dao/error.h"
#include "dao/io.h"

namespace dao {

void removeFile(const std::string& path) { std::remove(path.c_str()); }

void writeFileAtomically(const std::string& path, const std::string& what,
                         const std::function<void(std::ostream&)>& write) {
    const std::string partial = path + ".partial";
    bool ok = false;
    {
        std::ofstream out(partial, std::ios::binary);
        if (out) {
            write(out);
            ok = bool(out.flush());
        }
    }
    if (!ok) {
        removeFile(partial);
        throw InputError(path + ": cannot write the " + what);
    }
    if (std::rename(partial.c_str(), path.c_str()) != 0) {
        removeFile(partial);
        throw InputError(path + ": cannot move the " + what + " into place");
    }
}

void writeTextFile(const std::string& path, const std::string& what, const std::string& text) {
    writeFileAtomically(path, what, [&](std::ostream& out) { out << text; });
}

}  // namespace dao
