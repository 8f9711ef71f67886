#pragma once
// The receiving side of kuupvod's LCM traffic: kuupvo.pose_t and kuupvo.status_t on the configured channels,
// decoded and handed to callbacks. For tools and tests that watch the daemon (kuupvo-listen).
//
//   lcm::LCM lcm(ipc::resolve_lcm_url(config.url));
//   ipc::VoSubscriber subscriber(lcm, config.channels, {on_pose, on_status});
//   while (...) lcm.handleTimeout(100);
//
// It subscribes through LCM's C API: the C++ wrapper's member-function callback (lcm-cpp-impl.hpp) trips UBSan.
#include <cstdint>
#include <functional>

#include <lcm/lcm-cpp.hpp>

#include <kuupvo/pose_t.hpp>
#include <kuupvo/status_t.hpp>

#include "ipc/lcm_publisher/lcm_publisher.hpp"

namespace kuupvo::ipc {

struct VoHandlers {
    std::function<void(const kuupvo::pose_t&)> pose;      ///< may be empty: poses are then only counted
    std::function<void(const kuupvo::status_t&)> status;  ///< may be empty
};

class VoSubscriber {
public:
    /// Subscribes on `lcm` (which must outlive this object) to channels.pose and channels.status.
    VoSubscriber(lcm::LCM& lcm, const LcmChannelsConfig& channels, VoHandlers handlers);
    ~VoSubscriber();
    VoSubscriber(const VoSubscriber&) = delete;
    VoSubscriber& operator=(const VoSubscriber&) = delete;

    std::uint64_t poses() const { return poses_; }
    std::uint64_t statuses() const { return statuses_; }
    /// Messages on the channels that did not decode as their type (another sender, another type version).
    std::uint64_t undecodable() const { return undecodable_; }

private:
    static void on_pose(const lcm_recv_buf_t* buffer, const char* channel, void* self);
    static void on_status(const lcm_recv_buf_t* buffer, const char* channel, void* self);

    lcm::LCM& lcm_;
    VoHandlers handlers_;
    lcm_subscription_t* pose_subscription_ = nullptr;
    lcm_subscription_t* status_subscription_ = nullptr;
    std::uint64_t poses_ = 0;
    std::uint64_t statuses_ = 0;
    std::uint64_t undecodable_ = 0;
};

}  // namespace kuupvo::ipc
