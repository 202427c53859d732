// Instance, device selection, validation messenger, command submission.
#include "dao/gpu.h"

#include <algorithm>
#include <iterator>
#include <cctype>
#include <cstdio>
#include <cstring>

#include "dao/error.h"

namespace dao::gpu {

const char* resultName(VkResult result) {
    switch (result) {
#define DAO_CASE(x) \
    case x:         \
        return #x;
        DAO_CASE(VK_SUCCESS)
        DAO_CASE(VK_NOT_READY)
        DAO_CASE(VK_TIMEOUT)
        DAO_CASE(VK_INCOMPLETE)
        DAO_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
        DAO_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        DAO_CASE(VK_ERROR_INITIALIZATION_FAILED)
        DAO_CASE(VK_ERROR_DEVICE_LOST)
        DAO_CASE(VK_ERROR_MEMORY_MAP_FAILED)
        DAO_CASE(VK_ERROR_LAYER_NOT_PRESENT)
        DAO_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
        DAO_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
        DAO_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
        DAO_CASE(VK_ERROR_TOO_MANY_OBJECTS)
        DAO_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
        DAO_CASE(VK_ERROR_SURFACE_LOST_KHR)
        DAO_CASE(VK_ERROR_OUT_OF_DATE_KHR)
        DAO_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
        DAO_CASE(VK_ERROR_FRAGMENTED_POOL)
        DAO_CASE(VK_SUBOPTIMAL_KHR)
#undef DAO_CASE
        default:
            return "VK_ERROR (unknown)";
    }
}

void check(VkResult result, const char* what) {
    if (result == VK_ERROR_DEVICE_LOST)
        throw DeviceError(std::string("the Vulkan device was lost (a driver crash or GPU reset) in ") + what);
    if (result != VK_SUCCESS) {
        throw DeviceError(std::string(what) + " failed: " + resultName(result));
    }
}

namespace {

int deviceTypeRank(VkPhysicalDeviceType type) {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
        default: return 4;
    }
}

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool hasLayer(const char* name) {
    uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> layers(count);
    vkEnumerateInstanceLayerProperties(&count, layers.data());
    for (const auto& l : layers)
        if (std::strcmp(l.layerName, name) == 0) return true;
    return false;
}

VkInstance createInstance(const std::vector<const char*>& extensions, bool validate,
                          const VkDebugUtilsMessengerCreateInfoEXT* messengerInfo) {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "dao";
    app.pEngineName = "dao";
    app.apiVersion = VK_API_VERSION_1_3;

    std::vector<const char*> layers;
    VkValidationFeatureEnableEXT enables[] = {
        VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;

    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    std::vector<const char*> exts = extensions;
    if (validate) {
        if (!hasLayer("VK_LAYER_KHRONOS_validation"))
            throw DeviceError("validation needs VK_LAYER_KHRONOS_validation (Debian package vulkan-validationlayers)");
        layers.push_back("VK_LAYER_KHRONOS_validation");
        exts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
        // Messenger chained at creation so messages from vkCreateInstance itself are caught.
        features.pNext = messengerInfo;
        info.pNext = &features;
    }
    info.enabledLayerCount = static_cast<uint32_t>(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = static_cast<uint32_t>(exts.size());
    info.ppEnabledExtensionNames = exts.data();
    VkInstance instance = VK_NULL_HANDLE;
    VkResult r = vkCreateInstance(&info, nullptr, &instance);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
        throw DeviceError("no Vulkan 1.3 driver found (install mesa-vulkan-drivers for lavapipe)");
    check(r, "vkCreateInstance");
    return instance;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
    uint32_t count = 0;
    check(vkEnumeratePhysicalDevices(instance, &count, nullptr), "vkEnumeratePhysicalDevices");
    std::vector<VkPhysicalDevice> devices(count);
    check(vkEnumeratePhysicalDevices(instance, &count, devices.data()), "vkEnumeratePhysicalDevices");
    return devices;
}

VkPhysicalDevice selectDevice(VkInstance instance, const std::string& spec) {
    std::vector<VkPhysicalDevice> devices = physicalDevices(instance);
    if (devices.empty()) throw DeviceError("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
    auto props = [](VkPhysicalDevice d) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(d, &p);
        return p;
    };
    if (!spec.empty()) {
        bool numeric = std::all_of(spec.begin(), spec.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
        if (numeric) {
            const unsigned long index = spec.size() > 9 ? ~0ul : std::stoul(spec);
            if (index >= devices.size())
                throw DeviceError("Vulkan device " + spec + ": there are only " + std::to_string(devices.size()));
            return devices[index];
        }
        for (VkPhysicalDevice d : devices)
            if (lower(props(d).deviceName).find(lower(spec)) != std::string::npos) return d;
        throw DeviceError("Vulkan device \"" + spec + "\": no device name contains it");
    }
    VkPhysicalDevice best = VK_NULL_HANDLE;
    int bestRank = 1 << 30;
    for (VkPhysicalDevice d : devices) {
        VkPhysicalDeviceProperties p = props(d);
        if (p.apiVersion < VK_API_VERSION_1_3) continue;
        int rank = deviceTypeRank(p.deviceType);
        if (rank < bestRank) {
            best = d;
            bestRank = rank;
        }
    }
    if (best == VK_NULL_HANDLE) throw DeviceError("no Vulkan 1.3 device found");
    return best;
}

}  // namespace

std::vector<std::string> listDevices() {
    VkInstance instance = createInstance({}, false, nullptr);
    std::vector<std::string> names;
    for (VkPhysicalDevice d : physicalDevices(instance)) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(d, &p);
        names.push_back(p.deviceName);
    }
    vkDestroyInstance(instance, nullptr);
    return names;
}

VkBool32 VKAPI_PTR Context::onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                      VkDebugUtilsMessageTypeFlagsEXT,
                                      const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* self = static_cast<Context*>(user);
    self->messageCount_++;
    if (self->printMessages_) {
        const char* kind = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning";
        std::fprintf(stderr, "validation %s: %s\n", kind, data && data->pMessage ? data->pMessage : "(no text)");
    }
    return VK_FALSE;
}

Context::Context(const ContextOptions& options) : printMessages_(options.printMessages) {
    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messengerInfo.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                    VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messengerInfo.pfnUserCallback = &Context::onMessage;
    messengerInfo.pUserData = this;

    instance = createInstance(options.instanceExtensions, options.validate, &messengerInfo);
    try {
        if (options.validate) {
            auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
                vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
            if (!create) throw DeviceError("VK_EXT_debug_utils is not available");
            check(create(instance, &messengerInfo, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
        }
        physicalDevice = selectDevice(instance, options.device);
        vkGetPhysicalDeviceProperties(physicalDevice, &properties);
        vkGetPhysicalDeviceMemoryProperties(physicalDevice, &memoryProperties);
        if (properties.apiVersion < VK_API_VERSION_1_3)
            throw DeviceError(std::string(properties.deviceName) + " does not support Vulkan 1.3");
        VkPhysicalDeviceVulkan11Properties v11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_PROPERTIES};
        VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
        p2.pNext = &v11;
        vkGetPhysicalDeviceProperties2(physicalDevice, &p2);
        maxAllocationSize = v11.maxMemoryAllocationSize;
        // The occlusion pass's subgroup walk runs a subgroup of receivers in lockstep (shaders/occlusion.comp).
        const VkSubgroupFeatureFlags subgroupNeeds = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_VOTE_BIT |
                                                     VK_SUBGROUP_FEATURE_BALLOT_BIT | VK_SUBGROUP_FEATURE_SHUFFLE_BIT |
                                                     VK_SUBGROUP_FEATURE_SHUFFLE_RELATIVE_BIT;
        if ((v11.subgroupSupportedStages & VK_SHADER_STAGE_COMPUTE_BIT) == 0 ||
            (v11.subgroupSupportedOperations & subgroupNeeds) != subgroupNeeds)
            throw DeviceError(std::string(properties.deviceName) +
                              " lacks subgroup vote, ballot or shuffle operations in compute shaders");
        subgroupSize = v11.subgroupSize;

        uint32_t familyCount = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(physicalDevice, &familyCount, nullptr);
        std::vector<VkQueueFamilyProperties> families(familyCount);
        vkGetPhysicalDeviceQueueFamilyProperties(physicalDevice, &familyCount, families.data());
        bool found = false;
        for (uint32_t i = 0; i < familyCount && !found; ++i) {
            VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
            if ((families[i].queueFlags & need) == need) {
                queueFamily = i;
                found = true;
            }
        }
        if (!found) throw DeviceError(std::string(properties.deviceName) + " has no graphics+compute queue");

        VkPhysicalDeviceVulkan13Features have13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
        VkPhysicalDeviceFeatures2 have{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
        have.pNext = &have13;
        vkGetPhysicalDeviceFeatures2(physicalDevice, &have);
        // All three are required of every Vulkan 1.3 device; maintenance4 because the shaders are
        // SPIR-V for Vulkan 1.3, which sizes workgroups with LocalSizeId.
        if (!have13.dynamicRendering || !have13.synchronization2 || !have13.maintenance4)
            throw DeviceError(std::string(properties.deviceName) +
                              " lacks dynamicRendering, synchronization2 or maintenance4");

        VkPhysicalDeviceVulkan13Features want13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
        want13.dynamicRendering = VK_TRUE;
        want13.synchronization2 = VK_TRUE;
        want13.maintenance4 = VK_TRUE;
        VkPhysicalDeviceFeatures2 want{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
        want.pNext = &want13;
        want.features.fillModeNonSolid = have.features.fillModeNonSolid;

        float priority = 1.0f;
        VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
        queueInfo.queueFamilyIndex = queueFamily;
        queueInfo.queueCount = 1;
        queueInfo.pQueuePriorities = &priority;
        VkDeviceCreateInfo deviceInfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
        deviceInfo.pNext = &want;
        deviceInfo.queueCreateInfoCount = 1;
        deviceInfo.pQueueCreateInfos = &queueInfo;
        deviceInfo.enabledExtensionCount = static_cast<uint32_t>(options.deviceExtensions.size());
        deviceInfo.ppEnabledExtensionNames = options.deviceExtensions.data();
        checkCreate(vkCreateDevice(physicalDevice, &deviceInfo, nullptr, &device), device, "vkCreateDevice");
        vkGetDeviceQueue(device, queueFamily, 0, &queue);

        VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        poolInfo.queueFamilyIndex = queueFamily;
        checkCreate(vkCreateCommandPool(device, &poolInfo, nullptr, &commandPool), commandPool, "vkCreateCommandPool");

        VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1024},
                                        {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 64},
                                        {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1024}};
        VkDescriptorPoolCreateInfo dpInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        dpInfo.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
        dpInfo.maxSets = 256;
        dpInfo.poolSizeCount = uint32_t(std::size(sizes));
        dpInfo.pPoolSizes = sizes;
        checkCreate(vkCreateDescriptorPool(device, &dpInfo, nullptr, &descriptorPool), descriptorPool, "vkCreateDescriptorPool");
    } catch (...) {
        destroy();
        throw;
    }
}

Context::~Context() { destroy(); }

void Context::destroy() {
    if (device) {
        vkDeviceWaitIdle(device);
        if (descriptorPool) vkDestroyDescriptorPool(device, descriptorPool, nullptr);
        if (commandPool) vkDestroyCommandPool(device, commandPool, nullptr);
        vkDestroyDevice(device, nullptr);
        device = VK_NULL_HANDLE;
    }
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance, messenger_, nullptr);
        messenger_ = VK_NULL_HANDLE;
    }
    if (instance) {
        vkDestroyInstance(instance, nullptr);
        instance = VK_NULL_HANDLE;
    }
}

int Context::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags flags) const {
    for (uint32_t i = 0; i < memoryProperties.memoryTypeCount; ++i) {
        if ((typeBits & (1u << i)) && (memoryProperties.memoryTypes[i].propertyFlags & flags) == flags)
            return static_cast<int>(i);
    }
    return -1;
}

void Context::submitAndWait(const std::function<void(VkCommandBuffer)>& record) {
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = commandPool;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    checkCreate(vkAllocateCommandBuffers(device, &alloc, &cmd), cmd, "vkAllocateCommandBuffers");
    VkFence fence = VK_NULL_HANDLE;
    try {
        VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
        record(cmd);
        check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
        VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        checkCreate(vkCreateFence(device, &fenceInfo, nullptr, &fence), fence, "vkCreateFence");
        VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cmd;
        check(vkQueueSubmit(queue, 1, &submit, fence), "vkQueueSubmit");
        VkResult r = vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX);
        if (r == VK_ERROR_DEVICE_LOST) throw DeviceError("the Vulkan device was lost while running the frame");
        check(r, "vkWaitForFences");
    } catch (...) {
        if (fence) vkDestroyFence(device, fence, nullptr);
        vkFreeCommandBuffers(device, commandPool, 1, &cmd);
        throw;
    }
    vkDestroyFence(device, fence, nullptr);
    vkFreeCommandBuffers(device, commandPool, 1, &cmd);
}

VkDescriptorSet Context::allocateDescriptorSet(VkDescriptorSetLayout layout) {
    VkDescriptorSetAllocateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    info.descriptorPool = descriptorPool;
    info.descriptorSetCount = 1;
    info.pSetLayouts = &layout;
    VkDescriptorSet set = VK_NULL_HANDLE;
    checkCreate(vkAllocateDescriptorSets(device, &info, &set), set, "vkAllocateDescriptorSets");
    return set;
}

}  // namespace dao::gpu
