// Motor-control math in one include: FOC transforms and SVPWM, PI with anti-windup, low-pass
// filters, angle wrap/unwrap and the encoder tracking observer.
#pragma once

#include "plantar/common/angle.hpp"
#include "plantar/common/foc.hpp"
#include "plantar/common/lowpass.hpp"
#include "plantar/common/pi_controller.hpp"
