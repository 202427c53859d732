// PNG output through stb_image_write (Debian's libstb).
#include <algorithm>
#include <cstdio>

#include <stb_image_write.h>

#include "dao/error.h"
#include "dao/io.h"

namespace dao {

void writePng(const std::string& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba) {
    if (rgba.size() != size_t(width) * height * 4) throw InputError(path + ": image size does not match its pixels");
    writeFileAtomically(path, "PNG file", [&](std::ostream& out) {
        auto put = [](void* context, void* data, int size) {
            static_cast<std::ostream*>(context)->write(static_cast<const char*>(data), size);
        };
        if (!stbi_write_png_to_func(put, &out, int(width), int(height), 4, rgba.data(), int(width * 4)))
            out.setstate(std::ios::failbit);
    });
}

std::vector<uint8_t> downscaleImage(const std::vector<uint8_t>& rgba, uint32_t width, uint32_t height,
                                    uint32_t factor, uint32_t& outWidth, uint32_t& outHeight) {
    factor = std::max(1u, factor);
    outWidth = std::max(1u, width / factor);
    outHeight = std::max(1u, height / factor);
    std::vector<uint8_t> out(size_t(outWidth) * outHeight * 4);
    for (uint32_t y = 0; y < outHeight; ++y)
        for (uint32_t x = 0; x < outWidth; ++x)
            for (uint32_t c = 0; c < 4; ++c) {
                uint32_t sum = 0, count = 0;
                for (uint32_t dy = 0; dy < factor && y * factor + dy < height; ++dy)
                    for (uint32_t dx = 0; dx < factor && x * factor + dx < width; ++dx, ++count)
                        sum += rgba[(size_t(y * factor + dy) * width + x * factor + dx) * 4 + c];
                out[(size_t(y) * outWidth + x) * 4 + c] = uint8_t(count ? sum / count : 0);
            }
    return out;
}

std::vector<uint8_t> tileImages(const std::vector<std::vector<uint8_t>>& frames, uint32_t width, uint32_t height,
                                uint32_t columns, uint32_t& sheetWidth, uint32_t& sheetHeight) {
    const uint32_t n = static_cast<uint32_t>(frames.size());
    columns = std::max(1u, std::min(columns, n));
    const uint32_t rows = (n + columns - 1) / columns;
    sheetWidth = columns * width;
    sheetHeight = rows * height;
    std::vector<uint8_t> sheet(size_t(sheetWidth) * sheetHeight * 4, 255);
    for (uint32_t i = 0; i < n; ++i) {
        const uint32_t ox = (i % columns) * width, oy = (i / columns) * height;
        for (uint32_t y = 0; y < height; ++y)
            std::copy_n(frames[i].data() + size_t(y) * width * 4, size_t(width) * 4,
                        sheet.data() + (size_t(oy + y) * sheetWidth + ox) * 4);
    }
    return sheet;
}

}  // namespace dao
