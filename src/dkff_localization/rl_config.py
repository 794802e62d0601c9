"""Converts a robot_localization ekf_localization_node parameter YAML into a dkff_localization sensor-set config
(the top-level keys and the `inputs:` list, loaded over config/default.yaml). What has no equivalent is left
out with a warning that says why (docs/NODE.md, "Coming from robot_localization")."""
import math
import re

# robot_localization's 15-element _config vector.
AXES = ("x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "vroll", "vpitch", "vyaw", "ax", "ay", "az")
SENSOR_KEY = re.compile(r"^(odom|imu|pose|twist)(\d+)(.*)$")

# Top-level keys mapped one to one.
SAME_KEYS = {"frequency": "frequency", "map_frame": "map_frame", "odom_frame": "odom_frame",
             "base_link_frame": "base_frame", "publish_tf": "publish_tf", "transform_timeout": "transform_timeout"}
# Top-level keys with no equivalent, and why.
NO_EQUIVALENT = {
    "sensor_timeout": "the DKFF predicts to every output time and flags a silent input in /diagnostics",
    "process_noise_covariance": "the motion model differs (bicycle/skid with climb angle): tune the motion.*_psd "
                                "spectral densities (docs/MODEL.md)",
    "dynamic_process_noise_covariance": "the process noise is a spectral density integrated over each step",
    "print_diagnostics": "/diagnostics is always published",
    "debug": "no debug file; ~local_filters and /diagnostics show every input's state",
    "debug_out_file": "no debug file",
    "publish_acceleration": "the state has no acceleration",
    "permit_corrected_publication": "each output stamp is published once",
    "use_control": "no control input: the motion model uses the fused speeds and rates",
    "control_config": "no control input", "control_timeout": "no control input", "stamped_control": "no control input",
    "acceleration_limits": "no control input", "deceleration_limits": "no control input",
    "acceleration_gains": "no control input", "deceleration_gains": "no control input",
    "reset_on_time_jump": "a clock jump back by more than time_jump_threshold always resets",
    "predict_to_current_time": "the output is always predicted to the current time",
    "disabled_at_startup": "the node starts enabled; ~reset re-initializes",
    "initial_state": "handled through initialization.pose (x y z yaw); the other elements are not used",
    "initial_estimate_covariance": "its diagonal sets the initialization.*_stddev keys",
    "gravitational_acceleration": "set `gravity` per imu input",
    "history_length": "see smooth_lagged_data",
    "smooth_lagged_data": "mapped to out_of_order_window",
}


class ConversionError(ValueError):
    pass


def _node_params(doc):
    """The parameter dict: the file itself or, when it holds one node's namespace (ekf_se: {...}), that."""
    if not isinstance(doc, dict):
        raise ConversionError("the YAML must be a mapping of ekf_localization_node parameters")
    keys = [k for k in doc if isinstance(k, str)]
    looks_flat = any(k in SAME_KEYS or k == "two_d_mode" or SENSOR_KEY.match(k) for k in keys)
    if not looks_flat and len(doc) == 1 and isinstance(next(iter(doc.values())), dict):
        return next(iter(doc.values()))
    return doc


def _config_vector(value, key, warn):
    if not isinstance(value, (list, tuple)) or len(value) != 15 or not all(isinstance(b, bool) for b in value):
        warn("%s: expected 15 booleans [x y z roll pitch yaw vx vy vz vroll vpitch vyaw ax ay az]; input left out"
             % key)
        return None
    return {axis: bool(b) for axis, b in zip(AXES, value)}


def _gate_probability(threshold, dof):
    """robot_localization rejects a measurement whose Mahalanobis distance exceeds the threshold; the gate here
    is the chi-square quantile of the squared distance with the fused dimension as degrees of freedom."""
    from scipy.stats import chi2
    threshold = float(threshold)
    if not threshold < 1e150:  # robot_localization's default (the largest double): no gate
        return 0.0
    p = float(chi2.cdf(threshold ** 2, dof))
    return 0.0 if p >= 1.0 - 1e-12 else float("%.6g" % p)


def _unused(c, axes, key, why, warn):
    used = [a for a in axes if c[a]]
    if used:
        warn("%s: %s not fused: %s" % (key, " ".join(used), why))


def _convert_sensor(kind, name, params, two_d, warn):
    """One odomN/imuN/poseN/twistN with its suffixed keys -> an input dict, or None."""
    topic = params.get(name)
    c = _config_vector(params.get(name + "_config"), name + "_config", warn)
    if not isinstance(topic, str) or not topic:
        warn("%s: no topic; input left out" % name)
        return None
    if c is None:
        return None
    differential = bool(params.get(name + "_differential", False))
    out = {"name": name, "type": kind, "topic": topic}
    thresholds = []  # (rl key, fused dimension)
    if kind in ("odometry", "twist"):
        if differential and kind == "odometry":
            # A differentiated pose is a velocity: fuse the message's own twist instead (it must be filled).
            for pose_axis, twist_axis in (("x", "vx"), ("y", "vy"), ("yaw", "vyaw")):
                if c[pose_axis] and not c[twist_axis]:
                    c[twist_axis] = True
                    warn("%s_differential: %s differences fused as the message's %s (its twist must be filled)"
                         % (name, pose_axis, twist_axis))
            c.update(x=False, y=False, yaw=False)
        out.update(use_speed=c["vx"], use_yaw_rate=c["vyaw"], use_lateral_velocity=c["vy"])
        if kind == "odometry":
            _unused(c, AXES[:6], name, "the odometry input fuses the twist only (publish the pose as "
                    "PoseWithCovarianceStamped for a pose input, or use a gps input for a NavSatFix)", warn)
        _unused(c, ("vz", "vroll", "vpitch"), name, "not in the vehicle model (the body does not move "
                "vertically or roll; pitch rate comes from an imu)", warn)
        _unused(c, ("ax", "ay", "az"), name, "accelerations are fused from imu inputs only", warn)
        thresholds.append(("twist_rejection_threshold", sum(out[k] for k in ("use_speed", "use_yaw_rate",
                                                                               "use_lateral_velocity"))))
    elif kind == "imu":
        if differential and c["yaw"]:
            c["yaw"] = False
            c["vyaw"] = True
            warn("%s_differential: yaw differences fused as the gyro's yaw rate" % name)
        out.update(use_yaw_rate=c["vyaw"], use_pitch_rate=c["vpitch"] and not two_d,
                   use_longitudinal_accel=c["ax"] and not two_d,
                   use_orientation_yaw=c["yaw"], use_orientation_pitch=c["pitch"] and not two_d)
        if two_d and (c["vpitch"] or c["ax"] or c["pitch"]):
            warn("%s: two_d_mode: pitch, pitch rate and longitudinal acceleration not fused (2d model)" % name)
        if c["ax"] and not two_d:
            warn("%s: ax is fused as the specific force with gravity (it observes the climb angle); "
                 "the message must not have gravity removed" % name)
        _unused(c, ("x", "y", "z", "vx", "vy", "vz"), name, "an imu message has no position or velocity", warn)
        _unused(c, ("roll", "vroll"), name, "the vehicle model has no roll", warn)
        _unused(c, ("ay", "az"), name, "only the longitudinal specific force is modelled", warn)
        thresholds += [("pose_rejection_threshold", out["use_orientation_yaw"] + out["use_orientation_pitch"]),
                       ("angular_velocity_rejection_threshold", out["use_yaw_rate"] + out["use_pitch_rate"]),
                       ("linear_acceleration_rejection_threshold", int(out["use_longitudinal_accel"]))]
    else:  # pose
        out.update(use_x=c["x"], use_y=c["y"], use_z=c["z"] and not two_d, use_yaw=c["yaw"],
                   use_pitch=c["pitch"] and not two_d, differential=differential)
        if two_d and (c["z"] or c["pitch"]):
            warn("%s: two_d_mode: z and pitch not fused (2d model)" % name)
        _unused(c, ("roll",), name, "the vehicle model has no roll", warn)
        _unused(c, AXES[6:], name, "a PoseWithCovarianceStamped has no twist or acceleration", warn)
        thresholds.append(("pose_rejection_threshold", sum(out[k] for k in ("use_x", "use_y", "use_z", "use_yaw",
                                                                             "use_pitch"))))
    flags = [v for k, v in out.items() if k.startswith("use_")]
    if not any(flags):
        warn("%s: nothing this package can fuse is enabled; input left out" % name)
        return None

    probabilities = []
    for suffix, dof in thresholds:
        value = params.get(name + "_" + suffix)
        if value is None or dof == 0:
            continue
        try:
            probabilities.append(_gate_probability(value, dof))
        except (TypeError, ValueError):
            warn("%s_%s: not a number; ignored" % (name, suffix))
    if probabilities:
        # One gate per input here: the strictest of robot_localization's thresholds (0 = none).
        nonzero = [p for p in probabilities if p > 0.0]
        out["gate_probability"] = min(nonzero) if nonzero else 0.0
        if len(set(probabilities)) > 1:
            warn("%s: several rejection thresholds; one gate here, the strictest used" % name)
    if name + "_queue_size" in params:
        out["queue_size"] = int(params[name + "_queue_size"])
    if params.get(name + "_relative"):
        warn("%s_relative: no equivalent (measurements are absolute; a pose input can be differential, an imu "
             "input has a fixed yaw_offset [rad])" % name)
    return out


def _initialization(params, warn):
    """initialization: pose mode (robot_localization has no NavSatFix input) at initial_state, with the
    standard deviations from initial_estimate_covariance's diagonal."""
    init = {"mode": "pose"}
    state = params.get("initial_state")
    if isinstance(state, (list, tuple)) and len(state) == 15:
        init["pose"] = [float(state[0]), float(state[1]), float(state[2]), float(state[5])]
        if any(float(v) for i, v in enumerate(state) if i not in (0, 1, 2, 5)):
            warn("initial_state: only x y z yaw are used (initialization.pose); the rest starts at zero")
    elif state is not None:
        warn("initial_state: expected 15 numbers; ignored")
    cov = params.get("initial_estimate_covariance")
    if isinstance(cov, (list, tuple)) and len(cov) == 225:
        d = [float(cov[16 * i]) for i in range(15)]
        stddev = {"position_stddev": max(d[0], d[1]), "yaw_stddev": d[5], "velocity_stddev": max(d[6], d[7]),
                  "vertical_velocity_stddev": d[8], "yaw_rate_stddev": d[11], "alpha_stddev": d[4],
                  "alpha_rate_stddev": d[10]}
        for key, variance in stddev.items():
            if variance > 0.0:
                init[key] = float("%.6g" % math.sqrt(variance))
    elif cov is not None:
        warn("initial_estimate_covariance: expected 225 numbers (15 x 15); ignored")
    return init


def convert(doc):
    """(config dict, warnings) for the parsed robot_localization YAML `doc`."""
    warnings = []
    warn = warnings.append
    params = _node_params(doc)
    two_d = bool(params.get("two_d_mode", False))
    out = {"model": "2d" if two_d else "3d", "vehicle_profile": "skid"}
    for rl_key, key in SAME_KEYS.items():
        if rl_key in params:
            out[key] = params[rl_key]
    world = params.get("world_frame")
    odom = params.get("odom_frame", "odom")
    if world is not None and world == odom:
        # The continuous odom-frame instance: estimate in odom and publish odom -> base_link.
        out["map_frame"] = odom
        out["odom_frame"] = ""
        warn("world_frame = odom_frame: the estimate is in %s (map_frame) and TF %s -> base_link is published "
             "(odom_frame: \"\"); GPS or map inputs would make it jump" % (odom, odom))
    elif world is not None and world != params.get("map_frame", "map"):
        warn("world_frame %s is neither map_frame nor odom_frame; ignored (the estimate is in map_frame)" % world)
    if params.get("smooth_lagged_data"):
        out["out_of_order_window"] = float(params.get("history_length", 0.0))
    if "transform_timeout" in out and float(out["transform_timeout"]) > float(out.get("out_of_order_window", 0.5)):
        out["out_of_order_window"] = float(out["transform_timeout"])
        warn("transform_timeout > out_of_order_window: out_of_order_window raised to %g s" % out["transform_timeout"])
    if "frequency" in out and not 0.1 <= float(out["frequency"]) <= 1000.0:
        warn("frequency %s outside [0.1, 1000] Hz; left out (default 30)" % out.pop("frequency"))
    if "frequency" in out and float(out["frequency"]) < 2.0:
        out["local_filters_frequency"] = float(out["frequency"])  # the default 2 Hz may not exceed frequency
    out["initialization"] = _initialization(params, warn)

    kinds = {"odom": "odometry", "imu": "imu", "pose": "pose", "twist": "twist"}
    sensors = sorted({(m.group(1), int(m.group(2))) for m in map(SENSOR_KEY.match, map(str, params)) if m},
                     key=lambda s: (list(kinds).index(s[0]), s[1]))
    inputs = []
    known = set(SAME_KEYS) | set(NO_EQUIVALENT) | {"two_d_mode", "world_frame"}
    for prefix, index in sensors:
        name = "%s%d" % (prefix, index)
        converted = _convert_sensor(kinds[prefix], name, params, two_d, warn)
        if converted is not None:
            inputs.append(converted)
    common = {"", "_config", "_differential", "_relative", "_queue_size", "_nodelay"}
    sensor_suffixes = {"odom": common | {"_pose_rejection_threshold", "_twist_rejection_threshold"},
                       "pose": common | {"_pose_rejection_threshold"},
                       "twist": common | {"_twist_rejection_threshold"},
                       "imu": common | {"_pose_rejection_threshold", "_angular_velocity_rejection_threshold",
                                        "_linear_acceleration_rejection_threshold"}}
    for key in sorted(map(str, params)):
        m = SENSOR_KEY.match(key)
        if m and m.group(3) in sensor_suffixes[m.group(1)]:
            continue
        if m and m.group(3) == "_remove_gravitational_acceleration":
            warn("%s: gravity is part of the imu model (the specific force); the message keeps it" % key)
        elif key in NO_EQUIVALENT and key not in ("initial_state", "initial_estimate_covariance", "history_length",
                                                  "smooth_lagged_data"):
            warn("%s: no equivalent: %s" % (key, NO_EQUIVALENT[key]))
        elif key not in known:
            warn("%s: unknown key; ignored" % key)
    if not inputs:
        warn("no input converted: the node needs at least one (docs/NODE.md)")
    out["inputs"] = inputs
    return out, warnings
