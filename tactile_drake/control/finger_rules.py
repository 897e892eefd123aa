"""The finger controller's exchangeable rules, each a pure decision on fixed inputs: when
to release (the papers' slip direction, or a baseline without the frame chain or without
touch), how to grip (the papers' classified grasp force, or a fixed one), how to keep F2
(on the measured force as the papers, or on a predicted one) and what contact during the
carry means (nothing as in the papers, or a blocked transfer). The state machine
(finger_controller.step) picks one of each by the config's `release`, `grip`,
`force_limit`, `carry_contact`, `pivot`, `hold_repush`, `too_heavy`, `grip_lost`,
`turning` and `force_guard` (and the slip direction's `release_fingers`); the papers'
rules exactly (`paper`) are slip_direction, classified, measured, ignore, ignore,
classified, ignore, ignore, ignore, ignore (and either).

Release rules, asked while watching for the ground (RELEASE_WATCH):
    slip_direction  seed 000 §IV step 5: the selected slip, taken to AG, points toward
                    -x_AG (the ground pushes the object up in the grip)
    force_drop      the grip's measured load falls: the summed normal force, or the shear
                    the fingers carry along the direction they carried it when the watch
                    started, drops by a fraction below its value then (the ground takes
                    the load); sensor frames only, no frame chain. Along that direction,
                    not its magnitude: the ground takes the weight within one sample and
                    then pushes the object up through the grip, so the shear reverses
                    and its magnitude need not fall
    known_height    no touch: the hand has descended to where the ground is believed to be,
                    the hand's x_AG at grasp (the object stood on the floor there) minus
                    the believed table height
    The slip direction's load (`release_load_drop`, 0 the papers'): also when the
                    weight the shear carries along gravity has fallen by it since the
                    watch started: the ground pushes the object up into the grip, and a
                    light object pressed on it, pivoting about the pinch, shows no slip
    The slip direction's fingers (`release_fingers`):
    either          the papers': one finger's slip toward -x_AG releases
    both            both fingers' on the same sample: the ground pushes the object up
                    through the whole grip, while one patch alone can read a few um
                    toward -x_AG from a held object's swing (one hanging below the pinch)
Grip rules:
    classified      seed 001 §IV: the stiffness class sets the grasp force (F1 or the firm
                    target) and the re-push speed ratio; slip and a short shear margin
                    re-push while holding
    fixed           one grasp force for every object, re-push at v_p x 1, and no re-push on
                    slip or margin while holding (only the top-up to the grasp force)
    adaptive        the grip follows what the fingers feel, within a cap under F2: the
                    grasp closes to one modest force for every object (the class sets
                    only the re-push speed), then the hold re-pushes on slip, on a grip
                    short of its shear margin (the weight the shear carries), and on the
                    friction slip reveals: a re-push step whose shear rose with its
                    normal force (T = mu F: the contact slides) asks for another. Each
                    step shrinks over `force_slowdown_band` below the cap, so the force
                    approaches it instead of overshooting by a step
Force limits (F2), on every tick the fingers hold or close on the object:
    measured        the papers': closing stops (an emergency stop while grasping, the end
                    of a hold re-push step) once a measured F_k >= F2. The reading is a
                    sample and lags the true force (the sensor's own averaging), so a
                    hard object closed on can pass F2 in between
    predicted       F2 bounds the force predicted `lookahead` samples ahead from the last
                    two samples' rise (the object's stiffness x the closing speed, as the
                    sensor sees it): the closing slows linearly over a band below F2 and
                    stops at it, a hold re-push step starts only while the prediction is
                    below the hold limit, and a finger whose force predicted one sample
                    ahead passes F2 opens (an outside load, e.g. the object pressed on a
                    table, can raise the force with the fingers still; on the two-sample
                    prediction a hard object's grip would open after every hold re-push
                    step, a cycle)
The force guard (after the grasp, the modes the arm moves in; GUARDED_MODES):
    ignore          the papers': F2 acts only on the fingers' own closing
    halt            either finger's force at F2 - force_limit_margin (measured, or with
                    force_limit predicted its one-sample prediction on a still sample)
                    stops the fingers and halts the arm (FORCE_HALT, the arm told
                    EMERGENCY_STOP): an outside load (a table the held object is dragged
                    along, the empty fingers lowered onto it) raises the force with the
                    fingers still, and only the arm's stop ends it
    let_go          as halt, except where the arm lowers the held object onto a support
                    (the descent to the place, once the watch has settled; a set-down
                    for a re-grasp or of a too heavy object): the support pushes the
                    object into the grip, so the fingers open as they would on feeling
                    it (the release, the set-down's opening) instead of the arm halting
                    with the object pressed into it
Contact while carrying (HOLD, the arm lifting or moving to B, before the descent):
    ignore          the papers': only the descent watches for the ground
    raise           as stop, but the arm backs off, raises the carry and goes on
                    (FingerStatus.CARRY_RAISE; at most ArmTrajectoryConfig.max_carry_raise
                    above the planned carry), the fingers holding throughout
    stop            slip toward -x_AG on both fingers on a relaxed sample, once the hand
                    has risen clear of the floor it lifted from, means the object met
                    something: the fingers tell the arm (FingerStatus.CARRY_CONTACT),
                    which stops, and keep holding: a blocked transfer, not a dragged
                    object. Not a set-down: the carry meets a higher surface at its
                    edge, and an object released there falls beside it. Carried clear
                    of that floor, only slip out of the grip (+x_AG) re-pushes
                    (watching_carry): the first sample after the object meets a surface
                    can show mostly slip against the carry (z_AG), and a re-push started
                    on it would move the fingers through every later sample, blind to
                    the contact, while the object is dragged
Hold re-push speed (a step started by slip, a short shear margin or a relaxed grip):
    classified      the papers': v_p x the class's velocity ratio, as the grasp's re-push
    fast            v_p x max(the class's ratio, 1): a soft object's slip is caught at v_p,
                    not at a quarter of it (medium and hard unchanged). A sudden load can
                    pull an object out of a grip that static friction alone does not
                    hold faster than the soft class's slow re-push closes
One finger in contact (REPUSH, before the other touches):
    push            the papers': both fingers close at v_p until each reaches the grasp
                    force, so the first to touch pushes the object toward the other: a
                    light object slides away over its floor, a tall narrow one tips over
    wait            a finger in contact (F_k at least the contact force) waits while the
                    other closes at the grasp speed v0 until it touches too (or closes
                    to its limit short of an object standing off the middle: then the
                    first pushes it over); then both re-push as the papers'
A grasp off the object's middle (REPUSH, as the grasp ends, before the lift):
    ignore          the papers': the domes squeeze whatever they met
    regrasp         both contacts (the elements' positions weighted by their normal force)
                    lie off the domes' centres along z_AG, beyond `centring_offset`, on one
                    side: the domes met a curved flank or an edge, not the faces across
                    the middle, and squeezing pushes the object out of the grip sideways
                    (a cylinder off its axis squirts out). The fingers open and the arm
                    moves the grasp point toward them by `centring_gain` x the mean
                    offset (a dome of radius r on a cylinder of radius R, its axis d off
                    the pinch, touches it d r / (r + R) off it) and grasps again, sharing
                    max_regrasps with the pivot and the turning
A grasp off the centre of mass (HOLD, while the hand lifts the object off its floor):
    ignore          the papers': the object pinched off its centre of mass turns about
                    the pinch axis (seed 001 Fig. 8: the elements' shear turns with one
                    sense of rotation), slides and is dropped or released early
    regrasp         the shear's moment about the pinch axis over the weight the shear
                    carries is the centre of mass's offset from the pinch, along the
                    horizontal normal to the pinch axis (z_AG in the transfer): the
                    weight's torque m g d is all the torsion a hanging object puts in
                    the grip. Read on two still samples in a row once the hand has risen
                    `pivot_min_rise` (the object has left its floor, and the torque
                    builds within two samples), beyond `pivot_offset` on both
                    with one sign, it turns: the fingers ask the arm to set the object
                    back down, open, and the arm moves the grasp point by the offset
                    read toward the centre of mass and grasps again (at most
                    `max_regrasps` times). No re-push first: the torque is m g d however
                    hard the grip, the hard objects' firm target already sits within one
                    hold step of the hold limit, and a soft object is held at F1 so as
                    not to crush it. Lowered back, the object meets its floor before
                    the hand is where it grasped (it slid in the turn): the fingers open
                    as soon as they feel the floor take it (slip toward -x_AG on a
                    still sample, or the grip force rising with the fingers still),
                    not when the arm arrives (waiting would press it into the floor)
An object turning over the pinch (HOLD, while the arm carries the object):
    ignore          the papers': a grasp below the centre of mass holds the object as an
                    inverted pendulum: nothing but the patches' torsional friction keeps
                    it upright, the weight's torque m g h sin(tilt) grows as it tilts, and
                    it turns slowly (Drake's regularised friction creeps under any
                    torque), faster the more it has turned: carried for 40 s it arrives
                    tilted by tens of degrees, lands on an edge and falls over
    regrasp_higher  the weight's torque about the pinch axis, the shear's moment m g d
                    (d the centre of mass's offset along z_AG, as the pivot reads it), has
                    grown by `turning_moment` away from zero since the first reading of
                    this grasp, on `turning_samples` still samples in a row (d grows as
                    the object tilts): the centre of mass is above the pinch and the
                    object turns over it. The fingers ask the arm to set it down (as a
                    pivot; it rights itself on its floor when they open) and it is
                    grasped again `turning_shift` higher (-x_AG), nearer the centre of
                    mass (sharing max_regrasps with the pivot)
Too heavy (HOLD while carrying, grip adaptive):
    ignore          the papers': the grip holds at its limit whatever slides
    set_down        the last re-push step showed the contact sliding (shear rising with
                    the normal force) and the force is within `too_heavy_band` of the
                    cap: no grip within F2 holds it, so the arm sets it back down where it
                    was grasped and the fingers let go (open by loosen_distance as soon as
                    the floor is felt or the arm is there), a safe end (GAVE_UP). Also
                    when the grip vanishes as the hand lifts the object off its floor
                    (risen at most too_heavy_max_rise) after it reached the cap: the object
                    slid down through a grip at its limit and stands where it was; the
                    arm halts there (GAVE_UP; a set-down would bring the fingers down
                    onto it)
Out of re-grasps (HOLD while lifting, pivot regrasp):
    carry_on        the pivot and turning rules read nothing once max_regrasps are used:
                    the lift goes on with the object turning in the grip
    set_down        they read on: a pivot or turning read with no re-grasp left means no
                    grasp point found holds the object (a torque its patches cannot hold,
                    or an offset the re-grasps do not close), so it is set back down and
                    let go as a too heavy one (UNHOLDABLE, then GAVE_UP; a safe end).
                    Carried on, such objects turned out of the grip during the lift and
                    struck the fingers as they fell (2.2-2.6 N, past F2)
A vanishing grip (HOLD, RELEASE_WATCH):
    ignore          the papers': the arm goes on with empty fingers
    stop            either finger's measured force below the contact force on a new
                    sample: the object is gone, the fingers stop and the arm halts
                    (GRIP_LOST), so the hand never descends onto a dropped object; also
                    a grasp whose fingertips closed to their limit with no contact
                    force (the object pushed away before the other finger met it)
"""

import numpy as np

RELEASE_RULES = ("slip_direction", "force_drop", "known_height")
GRIP_RULES = ("classified", "fixed", "adaptive")
FORCE_LIMITS = ("measured", "predicted")
CARRY_CONTACT_RULES = ("ignore", "stop", "raise")
PIVOT_RULES = ("ignore", "regrasp")
CENTRING_RULES = ("ignore", "regrasp")
FIRST_CONTACT_RULES = ("push", "wait")
SET_DOWN_OPEN_RULES = ("floor", "arrived")
HOLD_REPUSH_RULES = ("classified", "fast")
TOO_HEAVY_RULES = ("ignore", "set_down")
TURNING_RULES = ("ignore", "regrasp_higher")
OUT_OF_REGRASPS_RULES = ("carry_on", "set_down")
GRIP_LOST_RULES = ("ignore", "stop")
RELEASE_FINGERS = ("either", "both")
FORCE_GUARD_RULES = ("ignore", "halt", "let_go")


def slip_direction_release(slip_AG, threshold, fingers="either"):
    """Release when either finger's selected slip in AG, slip_AG (2, 3) m, has an x_AG
    component below -threshold (m) (the papers'), or, fingers `both`, both fingers'."""
    down = slip_AG[:, 0] < -threshold
    return bool(np.all(down) if fingers == "both" else np.any(down))


def grip_load(forces, shear_S, reference_shear_S):
    """The grip's load [sum of F_k, sum of the shear carried along the reference] (N):
    F_k (2,) each finger's total measured normal force, shear_S (2, 3) its summed
    measured element shear in its sensor frame S, projected on the direction of
    reference_shear_S (2, 3), the shear when the watch started (a zero one counts 0)."""
    norms = np.linalg.norm(reference_shear_S, axis=1, keepdims=True)
    directions = np.divide(reference_shear_S, norms, out=np.zeros((2, 3)),
                           where=norms > 0)
    return np.array([np.sum(forces), np.sum(shear_S * directions)])


def load_dropped(load, reference, drop):
    """Release too when the weight the shear carries along gravity, `load` (N), has
    fallen at least `drop` (N) below `reference`, its value when the watch started (the
    ground pushes the object up into the grip). NaN reference: False."""
    return bool(reference - load >= drop)


def force_drop_release(load, reference, fraction):
    """Release when either component of the grip's load (2,) N has fallen below
    (1 - fraction) x its reference (2,) N, the load when the watch started."""
    return bool(np.any(np.asarray(load) < (1.0 - fraction) * np.asarray(reference)))


def known_height_release(x_AG_hand, x_AG_at_grasp, believed_height):
    """Release when the hand's x_AG (m, down) has reached x_AG_at_grasp - believed_height:
    the believed table top (m above the floor the object stood on at grasp)."""
    return bool(x_AG_hand >= x_AG_at_grasp - believed_height)


def grip_setpoint(grip, stiffness_class_force, fixed_force, velocity_ratio,
                  adaptive_force=None):
    """(grasp force N, re-push velocity ratio) of a grip rule: `classified` takes the
    class's force and the classifier's ratio, `fixed` the fixed force and ratio 1,
    `adaptive` its one grasp force and the classifier's ratio."""
    if grip == "fixed":
        return fixed_force, 1.0
    if grip == "adaptive":
        return adaptive_force, velocity_ratio
    return stiffness_class_force, velocity_ratio


def hold_repush_ratio(rule, velocity_ratio):
    """The velocity ratio (x v_p) a hold re-push step closes at, from the grip's ratio."""
    return max(velocity_ratio, 1.0) if rule == "fast" else velocity_ratio


def repushes_on_slip(grip):
    """Whether the grip re-pushes on slip or a short shear margin while holding."""
    return grip in ("classified", "adaptive")


def contact_slides(force, load, probe_force, probe_load, min_rise, ratio, min_load_rise):
    """What hold re-push steps showed, from the fingers' summed normal force and the
    load their shear carries (N) now and before the steps (probe_*): True if the contact
    slides (the load rose by at least `ratio` x its share load / force of the force's
    rise, friction-limited: load = mu force, and by at least `min_load_rise` N, above the
    reading's noise), False if it holds (the load stayed: the weight, not mu force),
    None while the force has risen by less than `min_rise` (N)."""
    rise = force - probe_force
    if not rise >= min_rise:
        return None
    share = probe_load / max(probe_force, 1e-12)
    # A held object's load reads within ~0.01 N of its weight from sample to sample; a
    # short step's share of that rise is smaller than the noise.
    return bool(load - probe_load >= max(ratio * share * rise, min_load_rise))


def step_scale(predicted, cap, band):
    """The factor in [0, 1] on an adaptive hold re-push step's distance: 1 while the
    largest predicted force (2,) N is at least `band` below the cap, 0 at it."""
    return float(np.clip((cap - np.max(predicted)) / band, 0.0, 1.0))


def too_heavy(sliding, forces, cap, band, carrying):
    """No grip within the cap holds the carried object: the last re-push step showed it
    sliding and the largest measured F_k (2,) N is within `band` of the cap."""
    return bool(carrying and sliding and np.max(forces) >= cap - band)


def grip_vanished(forces, contact_force):
    """The object has left the grip: either finger's measured F_k (2,) N below the
    contact force."""
    return bool(np.min(forces) < contact_force)


def predicted_force(sample_forces, previous_sample_forces, lookahead):
    """F_k (2,) N predicted `lookahead` samples ahead from the last two samples: never
    below the last one (a falling force is not taken to keep falling)."""
    sample_forces = np.asarray(sample_forces, dtype=float)
    rise = np.maximum(sample_forces - np.asarray(previous_sample_forces, dtype=float), 0.0)
    return sample_forces + lookahead * rise


def closing_scale(predicted, limit, band):
    """Per finger, the factor in [0, 1] on its closing speed: 1 while the predicted force
    (2,) N is at least `band` below `limit`, falling linearly to 0 at the limit."""
    return np.clip((limit - np.asarray(predicted, dtype=float)) / band, 0.0, 1.0)


def guard_reached(forces, limit):
    """force_guard halt: whether either finger's force (2,) N reached `limit` (N)."""
    return bool(np.max(forces) >= limit)


def passes_limit(predicted, limit):
    """Per finger, whether its predicted force (2,) N passes `limit`: it opens."""
    return np.asarray(predicted, dtype=float) > limit


def carry_contact(slip_AG, threshold, relaxed, carrying, rise, clearance):
    """The object met something while carried: a relaxed sample (the fingers did not
    move during it nor during the one before: the patch relaxes after a push) shows slip
    toward -x_AG beyond threshold (m) on both fingers, slip_AG (2, 3) m (something
    pushes the object up through the grip; a twist in the pinch moves the fingers'
    patches opposite ways), while the arm carries (lifts or
    moves to B) the held object and the hand has risen by `rise` >= `clearance` (m)
    since the grasp (below that, the grip still settles as the object leaves its floor)."""
    return bool(carrying and relaxed and rise >= clearance
                and np.all(slip_AG[:, 0] < -threshold))


def watching_carry(carrying, rise, clearance, slip_AG, threshold):
    """While the arm carries the held object clear of its floor (rise >= clearance, m),
    a slip that pulls it out of the grip (toward +x_AG beyond threshold on either finger,
    slip_AG (2, 3) m) still re-pushes; any other slip does not: the object is not
    falling, and a re-push step would move the fingers through the next sample, which
    then cannot show whether something pushes the object (carry_contact reads relaxed
    samples only)."""
    return bool(carrying and rise >= clearance and not np.any(slip_AG[:, 0] > threshold))


def centre_of_mass_offset(moment_AG, force_AG, min_load):
    """The centre of mass's offset (m) from the pinch along z_AG, the horizontal normal
    to the pinch axis y_AG, of an object hanging in the grip: moment_AG (3,) the
    measured shear's moment on both domes about their centres (N m; on a sphere the
    normal forces pass through the centre), force_AG (3,) the shear's force on both
    (N). The grip balances gravity, so moment = p_offset x (W x_AG) and the offset
    along z_AG is moment . y_AG / W, W = force . x_AG the weight carried. NaN below
    min_load (N): no weight carried, nothing to read."""
    weight = float(force_AG[0])
    if not weight >= min_load:
        return float("nan")
    return float(moment_AG[1]) / weight


def off_the_pinch(offsets, threshold):
    """The grasp holds the object off its middle: both fingers' contact offsets along
    z_AG (2,) m lie beyond `threshold` (m) on one side (NaN: no contact)."""
    offsets = np.asarray(offsets, dtype=float)
    return bool(np.all(np.abs(offsets) > threshold)
                and np.sign(offsets[0]) == np.sign(offsets[1]))


def below_the_domes(offsets_x_AG, threshold):
    """Both fingers' contact points (2,) m lie more than `threshold` (m) below their domes'
    centres along x_AG (down): the domes press on the object's top edges, not its faces
    (NaN: no contact)."""
    return bool(np.all(np.asarray(offsets_x_AG, dtype=float) > threshold))


def pivoting(offset, offset_before, threshold):
    """The object turns about the pinch axis: the offset read on this still sample and on
    the one before (m) lie beyond `threshold` (m) with one sign (NaN: not read)."""
    return bool(abs(offset) > threshold and abs(offset_before) > threshold
                and np.sign(offset) == np.sign(offset_before))


def turning_over(moment, reference, threshold):
    """The object turns over the pinch (its centre of mass above it): the weight's torque
    about the pinch axis read now, `moment` (the shear's moment, m g d with d the centre
    of mass's offset along z_AG), lies farther from zero than the grasp's first reading,
    `reference`, by at least `threshold` (all N m; a hanging object's swings back toward
    zero). NaN (not read): False."""
    return bool(abs(moment) - abs(reference) >= threshold)


def floor_felt(slip_AG, threshold, still, forces, previous_forces, max_rise):
    """A held object being set down meets its floor: on a still sample, slip toward
    -x_AG beyond threshold (m) on either finger (slip_AG (2, 3) m; the floor pushes it
    up through the grip), or either finger's F_k (2,) risen by more than max_rise (N)
    since the sample before (the fingers hold still: the floor presses it into them)."""
    return bool(slip_direction_release(slip_AG, threshold) and still) or bool(
        np.any(np.asarray(forces) - np.asarray(previous_forces) > max_rise))
