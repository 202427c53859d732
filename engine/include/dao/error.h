// dao: error types shared by the whole engine.
//
// Every failure the user can cause (a bad file, a bad value) is reported by throwing InputError;
// problems with the Vulkan device throw DeviceError. Tools catch both at the top of main and print
// one line "error: <what>" on stderr, then exit with the contract's code (1 input, 3 device).
#pragma once

#include <stdexcept>
#include <string>

namespace dao {

/// Bad input: unreadable or invalid model, out-of-range value. Exit code 1.
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// A model names a file outside its folder, which LoadOptions::allowExternalFiles would read
/// (an absolute path, a path or link that leads out). Exit code 1; tools name their option for it.
struct ExternalFileError : InputError {
    using InputError::InputError;
};

/// No usable Vulkan device, a missing feature, a lost device, or a device limit exceeded. Exit code 3.
struct DeviceError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// The scene needs more than the device allows (storage buffer range, allocation size, memory
/// heap, workgroup count): refused before anything is submitted. Exit code 3.
struct DeviceLimitError : DeviceError {
    using DeviceError::DeviceError;
};

/// The device (or the walk's own iteration limit) ended an occlusion walk early, so the frame is
/// wrong (Renderer::checkWalksComplete). Exit code 3; the viewer shows it and goes on.
struct WalkCutShortError : DeviceError {
    using DeviceError::DeviceError;
};

}  // namespace dao
