// sowsim::analytic — one device scene as the analytic level sees it: which device (the one list,
// sowsim/common/devices.hpp), its parameter struct (the others are ignored), the compensation stage
// and the sample size.
//
// For the SCENE engineer's parser: every member has the published default, so a parser only
// overwrites what the document gives; JSON names should be the member names (units in the names).
// check_scene() reports semantic problems with JSON-pointer paths built from those member names,
// relative to the scene object (e.g. "/cell_wheel/operating/point/meter_speed_rpm").
#pragma once

#include "sowsim/analytic/cell_wheel.hpp"
#include "sowsim/analytic/compensation.hpp"
#include "sowsim/analytic/finger_spoon.hpp"
#include "sowsim/analytic/horizontal_disc.hpp"
#include "sowsim/analytic/pickup_finger.hpp"
#include "sowsim/common/devices.hpp"
#include "sowsim/common/result.hpp"

#include <string_view>
#include <vector>

namespace sowsim::analytic {

using sowsim::Device; // the one device list

struct SampleParams {
    int spacings_per_replicate = 250; // consecutive spacings measured (standards: about 250)
    double section_length_m = 1.0;    // seeds per metre sections
    bool record_events = true;        // fill the per-seed / per-event vectors of the output
};

// One parameter struct per SOWSIM_DEVICES row, named as the device.
struct DeviceScene {
    Device device = Device::cell_wheel;
#define SOWSIM_DEVICE_PARAMS_MEMBER(id, name, params) params id;
    SOWSIM_DEVICES(SOWSIM_DEVICE_PARAMS_MEMBER)
#undef SOWSIM_DEVICE_PARAMS_MEMBER
    CompensationParams compensation; // any device; the study is on the horizontal disc
    SampleParams sample;
};

DeviceScene default_scene(Device device);

// Calls f with the scene's own parameter struct (const or not as the scene); generated from the
// device list, so a device-generic step is written once over what every Params struct has.
template <class S, class F> decltype(auto) visit_params(S& scene, F&& f) {
    switch (scene.device) {
#define SOWSIM_DEVICE_VISIT(id, name, params)                                                      \
    case Device::id:                                                                               \
        return f(scene.id);
        SOWSIM_DEVICES(SOWSIM_DEVICE_VISIT)
#undef SOWSIM_DEVICE_VISIT
    }
    return f(scene.cell_wheel); // not reached: the switch covers the enum
}

// Semantic checks (operating point resolvable, positive sizes, ranges the formulas need).
std::vector<FieldError> check_scene(const DeviceScene& scene);

} // namespace sowsim::analytic
