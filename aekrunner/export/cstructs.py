"""ctypes mirrors of the portable C runtime's structs (aekrunner/export/c/runtime/*.h), one per struct.

Why a module of its own: the host bridge (`aek run --runtime c`, through `tables.Tables`) and the C
runtime's tests read and write the C's memory through these classes, so there must be exactly one
mirror of each struct. They mirror the host build, where `real` is double (cbuild.FLAGS). A
mirror that drifts from its header reads the wrong bytes without any error, so tests/export
compiles a probe of sizeof and offsetof of every field (nested ones included) and compares it
with each class here (MIRRORS).
"""

from __future__ import annotations

import ctypes
from ctypes import CFUNCTYPE, POINTER, c_char_p, c_int, c_int32, c_int64, c_ubyte, c_ulong, c_void_p

real = ctypes.c_double  # the host build's `real` (-DAEK_REAL_DOUBLE)
REAL_P = POINTER(real)
STRS = POINTER(c_char_p)

# the headers' default maxima
POLYGON_MAX = 32  # aek_geometry.h
CORRECTIONS_MAX = 64  # aek_correction.h
CORRECTION_EVENTS_MAX = 64
HITS_MAX = 256  # aek_partition.h
WINDOWS_MAX = 16
MOVING_AVERAGE_MAX_WINDOW = 64  # aek_light.h
CONDITIONS_MAX = 16  # aek_conditions.h
STEP_WINDOW_MAX = 1250


# ---- aek_state.h ----------------------------------------------------------------------------------

class CState(ctypes.Structure):
    _fields_ = [("time_ms", c_int32), *[(n, real) for n in (
        "forward", "turn", "pwm_offset", "gyro", "gyro_offset", "pitch", "yaw", "enc_left",
        "enc_right", "battery_mv")], ("pwm_left", c_int), ("pwm_right", c_int), *[(n, real) for n in (
            "x", "y", "heading", "distance", "min_x", "max_x", "min_y", "max_y", "light_raw",
            "light_smooth", "light_norm")], ("color", c_int),
        *[(n, real) for n in ("hue", "saturation", "brightness")], ("sonar_mm", real),
        ("scan_active", c_int), ("scan_seq", c_int32), ("scan_start_heading", real),
        ("scan_hits", c_int32)]


# ---- aek_balancer.h -------------------------------------------------------------------------------

class CBalancerParams(ctypes.Structure):
    _fields_ = [("a_d", real), ("a_r", real), ("k_f", real * 4), ("k_i", real), ("k_phidot", real),
                ("k_thetadot", real), ("battery_gain", real), ("battery_offset", real),
                ("exec_period_s", real)]


class CBalancer(ctypes.Structure):
    _fields_ = [("params", CBalancerParams), ("err_theta", real), ("psi", real), ("theta_lpf", real),
                ("theta_ref", real), ("thetadot_cmd_lpf", real), ("saturated", c_int)]


class CDirectDrive(ctypes.Structure):
    _fields_ = [("turn_gain", real), ("saturated", c_int)]


class CDrive(ctypes.Structure):
    _fields_ = [("limit", c_int), ("ticks", c_ulong), ("saturated_ticks", c_ulong)]


# ---- aek_odometry.h -------------------------------------------------------------------------------

class COdometry(ctypes.Structure):
    _fields_ = [(name, real) for name in (
        "wheel_radius_mm", "d_mm", "k", "e0_left", "e0_right", "yaw0", "distance", "x", "y",
        "omega_rad", "min_x", "max_x", "min_y", "max_y")]


# ---- aek_light.h ----------------------------------------------------------------------------------

class CMovingAverage(ctypes.Structure):
    _fields_ = [("window", c_int), ("i", c_int), ("n", c_int), ("sum", real),
                ("buf", real * MOVING_AVERAGE_MAX_WINDOW)]


class CCalibration(ctypes.Structure):
    _fields_ = [("white", real), ("black", real), ("gray", real), ("has_gray", c_int),
                ("scale", real), ("t_low", real), ("t_high", real)]


class CHue(ctypes.Structure):
    _fields_ = [("color", c_int), ("lo_deg", real), ("hi_deg", real)]


class CHueClasses(ctypes.Structure):
    _fields_ = [("hues", POINTER(CHue)), ("n", c_int), ("saturation", real), ("brightness", real)]


# ---- aek_geometry.h -------------------------------------------------------------------------------

class CRegion(ctypes.Structure):
    _fields_ = [("circle", c_int), ("a", real), ("b", real), ("c", real), ("d", real),
                ("n", c_int), ("xs", real * POLYGON_MAX), ("ys", real * POLYGON_MAX)]


# ---- aek_correction.h -----------------------------------------------------------------------------

class CPose(ctypes.Structure):
    _fields_ = [("x", real), ("y", real), ("heading", real)]


class CAdjust(ctypes.Structure):
    _fields_ = [("present", c_int), ("relative", c_int), ("value", real)]


class CCorrection(ctypes.Structure):
    _fields_ = [("id", c_int), ("area", CRegion), ("heading", CAdjust), ("x", CAdjust), ("y", CAdjust)]


class CCorrectionEvent(ctypes.Structure):
    _fields_ = [("time_ms", c_int32), ("id", c_int), ("before", CPose), ("after", CPose)]


class CCorrectionSet(ctypes.Structure):
    _fields_ = [("armed", POINTER(CCorrection)), ("n_armed", c_int),
                ("inside", c_ubyte * CORRECTIONS_MAX), ("done", c_ubyte * CORRECTIONS_MAX),
                ("events", CCorrectionEvent * CORRECTION_EVENTS_MAX), ("n_events", c_int),
                ("events_lost", c_int32)]


# ---- aek_partition.h ------------------------------------------------------------------------------

class CHit(ctypes.Structure):
    _fields_ = [("rel_deg", real), ("mm", real)]


class CWindow(ctypes.Structure):
    _fields_ = [("from_deg", real), ("to_deg", real)]


class CSearch(ctypes.Structure):
    _fields_ = [("angle_window_deg", real), ("range_mm", real), ("hits", CHit * HITS_MAX),
                ("n_hits", c_int), ("hits_lost", c_int32), ("start_heading", real),
                ("samples", c_int32)]


# ---- aek_controllers.h ----------------------------------------------------------------------------

class CTraceMethod(ctypes.Structure):
    _fields_ = [("edge", c_int), *[(n, real) for n in ("speed", "p", "i", "d", "target")]]


class CNavigateMethod(ctypes.Structure):
    _fields_ = [(n, real) for n in ("x", "y", "speed", "p", "i", "d")]


class CTurnMethod(ctypes.Structure):
    _fields_ = [("relative", c_int), *[(n, real) for n in ("angle_deg", "speed", "tolerance_deg", "p")]]


class CStraightMethod(ctypes.Structure):
    _fields_ = [(n, real) for n in ("speed", "p", "d")]


class CScanMethod(ctypes.Structure):
    _fields_ = [("direction", c_int), ("speed", real), ("range_mm", real), ("detect", POINTER(CWindow)),
                ("n_detect", c_int)]


class CMethodAs(ctypes.Union):
    _fields_ = [("trace", CTraceMethod), ("navigate", CNavigateMethod), ("turn", CTurnMethod),
                ("straight", CStraightMethod), ("scan", CScanMethod)]


class CMethod(ctypes.Structure):
    _fields_ = [("kind", c_int), ("label", c_char_p), ("as", CMethodAs)]


class CRamp(ctypes.Structure):
    _fields_ = [("to", real), ("over", real), ("by", c_int)]


class CLineTrace(ctypes.Structure):
    _fields_ = [*[(n, real) for n in ("speed", "target", "p", "i", "d", "edge_sign")],
                ("polarity", c_int), ("turn_limit", real), ("prev", real), ("sum", real), ("fresh", c_int)]


class CNavigateTo(ctypes.Structure):
    _fields_ = [*[(n, real) for n in ("tx", "ty", "speed", "p", "d", "turn_limit", "prev")], ("fresh", c_int)]


class CTurn(ctypes.Structure):
    _fields_ = [("angle", real), ("relative", c_int), ("speed", real), ("tolerance", real), ("p", real),
                ("finished", c_int), ("goal", real)]


class CStraight(ctypes.Structure):
    _fields_ = [(n, real) for n in ("speed", "p", "d", "turn_limit", "hold", "prev")]


class CScan(ctypes.Structure):
    _fields_ = [("speed", real), ("direction", c_int)]


class CRamped(ctypes.Structure):
    _fields_ = [("start_speed", real), ("to", real), ("over", real), ("by_distance", c_int),
                ("finished", c_int), ("at0", real)]


class CControllerAs(ctypes.Union):
    _fields_ = [("trace", CLineTrace), ("navigate", CNavigateTo), ("turn", CTurn),
                ("straight", CStraight), ("scan", CScan)]


class CController(ctypes.Structure):
    _fields_ = [("kind", c_int), ("ramped", c_int), ("ramp", CRamped), ("as", CControllerAs)]


# ---- aek_conditions.h -----------------------------------------------------------------------------

class CArea(ctypes.Structure):
    _fields_ = [("shape", c_int), ("x1", real), ("y1", real), ("x2", real), ("y2", real),
                ("cx", real), ("cy", real), ("r", real), ("n", c_int), ("xs", REAL_P), ("ys", REAL_P)]


class CEnd(ctypes.Structure):
    _fields_ = [("kind", c_int), ("branch", c_int), ("area", CArea), ("distance_mm", real),
                ("time_ms", real), ("color", c_int), ("samples", c_int), ("above", real),
                ("over_ms", real), ("angle_deg", real), ("below_mm", real), ("above_deg", real),
                ("hold_ms", real)]


class CAreaCond(ctypes.Structure):
    _fields_ = [("region", CRegion)]


class CDistanceCond(ctypes.Structure):
    _fields_ = [("mm", real), ("d0", real)]


class CTimeCond(ctypes.Structure):
    _fields_ = [("ms", c_int64), ("t0", c_int32)]


class CColorCond(ctypes.Structure):
    _fields_ = [("color", c_int), ("samples", c_int), ("run", c_int32)]


class CStepCond(ctypes.Structure):
    _fields_ = [("threshold", real), ("window", c_int), ("last_std", real), ("i", c_int), ("n", c_int),
                ("s", real), ("ss", real), ("shift", real), ("buf", real * STEP_WINDOW_MAX)]


class CTurnedCond(ctypes.Structure):
    _fields_ = [("deg", real), ("h0", real)]


class CSonarCond(ctypes.Structure):
    _fields_ = [("mm", real)]


class CPitchCond(ctypes.Structure):
    _fields_ = [("above_deg", real), ("hold_ms", real), ("since", c_int32)]


class CCondUnion(ctypes.Union):
    _fields_ = [("area", CAreaCond), ("distance", CDistanceCond), ("time", CTimeCond),
                ("color", CColorCond), ("step", CStepCond), ("turned", CTurnedCond),
                ("sonar", CSonarCond), ("pitch", CPitchCond)]


class CCondition(ctypes.Structure):
    _fields_ = [("kind", c_int), ("u", CCondUnion)]


class CConditionSet(ctypes.Structure):
    _fields_ = [("n", c_int), ("conditions", CCondition * CONDITIONS_MAX)]


# ---- aek_plan.h -----------------------------------------------------------------------------------

class CBranch(ctypes.Structure):
    _fields_ = [("index", c_int), ("reason", c_int)]


class CExprNode(ctypes.Structure):
    _fields_ = [("op", c_int), ("obs", c_int)]


class CCase(ctypes.Structure):
    _fields_ = [("nodes", POINTER(CExprNode)), ("n_nodes", c_int), ("branch", CBranch)]


class CBlock(ctypes.Structure):
    _fields_ = [("method", CMethod), ("ramp", POINTER(CRamp)), ("pwm_offset", real),
                ("ends", POINTER(CEnd)), ("end_branches", POINTER(CBranch)), ("n_ends", c_int),
                ("corrections", POINTER(c_int)), ("n_corrections", c_int),
                ("detect_obs", POINTER(c_int)), ("next", CBranch)]


class CDecision(ctypes.Structure):
    _fields_ = [("cases", POINTER(CCase)), ("n_cases", c_int), ("otherwise", CBranch)]


class CExit(ctypes.Structure):
    _fields_ = [("branch", CBranch)]


class CItemAs(ctypes.Union):
    _fields_ = [("block", CBlock), ("decision", CDecision), ("exit", CExit)]


class CItem(ctypes.Structure):
    _fields_ = [("kind", c_int), ("section", c_int), ("name", c_int), ("as", CItemAs)]


class CPlan(ctypes.Structure):
    _fields_ = [("drive", c_int), ("balancer", CBalancerParams), ("wheel_radius_mm", real),
                ("half_tread_mm", real), ("gyro_offset", real), ("heading", c_int), ("white", real),
                ("black", real), ("has_gray", c_int), ("gray", real), ("smoothing", c_int),
                ("hues", POINTER(CHue)), ("n_hues", c_int), ("saturation_pct", real),
                ("brightness_pct", real), ("rgb", c_int), ("items", POINTER(CItem)),
                ("n_items", c_int), ("corrections", POINTER(CCorrection)), ("n_corrections", c_int),
                ("start", CBranch), ("section_names", STRS), ("n_sections", c_int),
                ("item_names", STRS), ("n_item_names", c_int), ("reasons", STRS), ("n_reasons", c_int),
                ("obs_names", STRS), ("n_obs", c_int), ("correction_names", STRS)]


# ---- aek_runtime.h --------------------------------------------------------------------------------

ENCODERS = CFUNCTYPE(None, c_void_p, POINTER(real), POINTER(real))
READ = CFUNCTYPE(real, c_void_p)
TIME = CFUNCTYPE(c_int32, c_void_p)
SET_PWM = CFUNCTYPE(None, c_void_p, c_int, c_int)
ADVANCE = CFUNCTYPE(None, c_void_p, c_int32)
COLOR_RGB = CFUNCTYPE(None, c_void_p, POINTER(real), POINTER(real), POINTER(real))
HOST_RUN = CFUNCTYPE(None, c_void_p, c_void_p)


class CHal(ctypes.Structure):
    _fields_ = [("ctx", c_void_p), ("encoders", ENCODERS), ("light_raw", READ), ("gyro_raw", READ),
                ("sonar_mm", READ), ("battery_mv", READ), ("time_ms", TIME), ("set_pwm", SET_PWM),
                ("advance", ADVANCE), ("color_rgb", COLOR_RGB)]


class CEvent(ctypes.Structure):
    _fields_ = [("time_ms", c_int32), ("type", c_int), ("a", c_int), ("b", c_int), ("c", c_int),
                ("pose", real * 6)]


class CTaskStats(ctypes.Structure):
    _fields_ = [("period_ms", c_int), ("priority", c_int), ("calls", c_int32), ("total_ns", c_int64),
                ("max_ns", c_int64)]


CLOCK = CFUNCTYPE(c_int64, c_void_p)


# C struct name -> its mirror: what the layout probe checks
MIRRORS: dict[str, type[ctypes.Structure | ctypes.Union]] = {
    "aek_state": CState,
    "aek_balancer_params": CBalancerParams, "aek_balancer": CBalancer, "aek_direct_drive": CDirectDrive,
    "aek_drive": CDrive, "aek_odometry": COdometry, "aek_moving_average": CMovingAverage,
    "aek_light_calibration": CCalibration, "aek_hue": CHue, "aek_hue_classes": CHueClasses,
    "aek_region": CRegion, "aek_pose": CPose, "aek_adjust": CAdjust, "aek_correction": CCorrection,
    "aek_correction_event": CCorrectionEvent, "aek_correction_set": CCorrectionSet,
    "aek_partition_hit": CHit, "aek_window": CWindow, "aek_partition_search": CSearch,
    "aek_trace_method": CTraceMethod, "aek_navigate_method": CNavigateMethod,
    "aek_turn_method": CTurnMethod, "aek_straight_method": CStraightMethod,
    "aek_scan_method": CScanMethod, "aek_method": CMethod, "aek_ramp": CRamp,
    "aek_line_trace": CLineTrace, "aek_navigate_to": CNavigateTo, "aek_turn": CTurn,
    "aek_straight": CStraight, "aek_scan": CScan, "aek_ramped": CRamped, "aek_controller": CController,
    "aek_area": CArea, "aek_end": CEnd, "aek_area_condition": CAreaCond,
    "aek_distance_condition": CDistanceCond, "aek_time_condition": CTimeCond,
    "aek_color_condition": CColorCond, "aek_step_condition": CStepCond,
    "aek_turned_condition": CTurnedCond, "aek_sonar_condition": CSonarCond,
    "aek_pitch_condition": CPitchCond, "aek_condition": CCondition, "aek_condition_set": CConditionSet,
    "aek_branch": CBranch, "aek_expr_node": CExprNode, "aek_case": CCase, "aek_block": CBlock,
    "aek_decision": CDecision, "aek_exit": CExit, "aek_item": CItem, "aek_plan": CPlan,
    "aek_hal": CHal, "aek_event": CEvent, "aek_task_stats": CTaskStats,
}
