"""The finger controller of seed 000 §IV (steps 1-6) and seed 001 §IV: grasp slowly,
classify stiffness, re-push to the grasp force, hold against slip, and release when the
slip seen in the arm frame AG turns toward -x_AG (the object touched the ground). The
release and grip rules are exchangeable (config `release`, `grip`; finger_rules.py): the
papers' rules are the defaults, the others are baselines to compare them against. Two
rules beyond the papers guard the force limit and the carry (config `force_limit`,
`carry_contact`; finger_rules.py): they are on by default; `paper` turns them off.

Modes (FingerMode) and the transitions `step` makes:
    STANDBY       --arm START_GRASP-->                                  GRASP
    GRASP         --contact (new sample)-->                             CLASSIFY
                  (grip fixed: no classification, straight to           REPUSH)
    CLASSIFY      --stiffness class latched-->                          REPUSH
    REPUSH        --every finger at its grasp force (early ones wait)-->  HOLD
                  (first_contact wait: a finger in contact waits until the
                  other touches, which closes at v0)
                  (centring regrasp: both contacts off the pinch along z_AG
                  on one side-->                                        PIVOT_HOLD, the
                  arm opens there and moves the grasp point toward them)
    HOLD          --slip (new sample)--> re-push one step, stays        HOLD
    HOLD          --arm START_RELEASE-->                                RELEASE_WATCH
    RELEASE_WATCH --the release rule fires (from the release_settle_samples-th new
                  sample of the watch on)-->                            LOOSEN
                  (slip_direction: selected slip toward -x_AG, on a new still sample;
                  force_drop: the grip's load fell, on a new sample; known_height: the
                  commanded hand position reached the believed table top, any tick)
    RELEASE_WATCH --+x_AG slip (new sample)--> re-push one step, stays  RELEASE_WATCH
    LOOSEN        --opened by loosen_distance (on that tick)-->          RELEASE_ENDED
    RELEASE_ENDED --arm RETURN-->                                       STANDBY
    HOLD          --carry contact: arm NONE (lifting, to B), -x_AG slip on a relaxed
                  sample (carry_contact stop)-->                        CARRY_CONTACT
    HOLD          --pivot: the offset of the centre of mass read on two still samples
                  while lifting (pivot regrasp; finger_rules.py)-->       PIVOT_HOLD
    HOLD          --turning: the weight's torque about the pinch axis grows on two
                  still samples while lifting (turning regrasp_higher)--> PIVOT_HOLD
                  (then as a pivot, the grasp point moved up, not along the faces)
    PIVOT_HOLD    --arm REGRASP (set down at the grasp point), or the floor felt
                  first (new sample; finger_rules.floor_felt; set_down_open
                  floor)-->                                             REGRASP_OPEN
    REGRASP_OPEN  --opened by regrasp_open_distance-->                  REGRASP_OPENED
                  (the grasp offset output moves by the offset read, toward it)
    REGRASP_OPENED --arm START_GRASP (moved by the offset)-->           GRASP
    HOLD          --carry contact with carry_contact raise-->          CARRY_RAISE
    CARRY_RAISE   --arm AVOID (backing off, raising the carry)-->       HOLD
    HOLD          --too heavy: sliding at the force cap while carried
                  (too_heavy set_down)-->                               TOO_HEAVY
    HOLD          --a pivot or turning read with no re-grasp left
                  (out_of_regrasps set_down)-->                         UNHOLDABLE
    TOO_HEAVY, UNHOLDABLE --arm REGRASP (set down at the grasp point), or the floor
                  felt first-->                                         LET_GO
    LET_GO        --opened by loosen_distance-->                        GAVE_UP
    HOLD, RELEASE_WATCH --either F_k below the contact force on a new sample
                  (grip_lost stop)-->                                   GRIP_LOST
                  (too_heavy set_down, HOLD lifting it off its floor after the grip
                  reached the cap: slid out through it, left standing-->  GAVE_UP)
    GRASP, REPUSH --both fingertips closed to their limit, no contact force on a new
                  sample (grip_lost stop: nothing between them)-->      GRIP_LOST
                  (a grasp the turning rule raised: over the object's top, back
                  down, as a re-grasp, the fingers opened wide-->       PIVOT_HOLD)
    REPUSH        --a raised grasp ending with both contacts below the domes'
                  centres, or closed to the limit short of the grasp force (turning
                  regrasp_higher: on the object's top edges): back down,
                  as above-->                                           PIVOT_HOLD
    GRASP, CLASSIFY, REPUSH --closing with any F_k >= F2-->             EMERGENCY_STOP
    HOLD, RELEASE_WATCH, RELEASE_ENDED, PIVOT_HOLD, REGRASP_OPENED, TOO_HEAVY,
    CARRY_RAISE --any F_k >= F2 - force_limit_margin, or, predicted, its one-sample
                  prediction on a still sample (force_guard halt)-->    FORCE_HALT
                  (force_guard let_go, lowering onto a support: RELEASE_WATCH settled
                  --> LOOSEN, PIVOT_HOLD --> REGRASP_OPEN, TOO_HEAVY --> LET_GO)
    FORCE_HALT    --a finger whose force rose past it on the last sample opens at
                  loosen_speed until the next one (final otherwise)-->  FORCE_HALT
EMERGENCY_STOP is final: the targets freeze and the arm is told to hold; so is
CARRY_CONTACT, holding the object where the carry met something (the arm is told so and
holds too), GAVE_UP (open beside the set-down object), GRIP_LOST and FORCE_HALT (the arm
is told EMERGENCY_STOP: an outside load, a table the held object or the empty fingers
are pressed on, is near F2, and the fingers stop closing). In HOLD and RELEASE_WATCH, F2 caps the re-push instead: a step is dropped once
any F_k >= F2. With force_limit predicted, F2 bounds the predicted force instead
(finger_rules.py): the closing slows below it and a finger predicted past it opens, so it
is never reached.

The step reads top to bottom: `Readings` derives what the rules read (each at its first
use), the current mode's handler (HANDLERS) returns the next mode, each finger's closing
distance this tick and the state fields it changes, and F2 filters that closing last,
in every mode (_force_limit). A sample is *still* when the fingers did not move during
it (its displacements are then the object's, not the fingers' push) and *relaxed* when
they did not move during the one before either (the contact patch has relaxed).

Motion: each finger's fingertip (dome centre) target moves along x_FG; finger 1 closes
toward -x_FG, finger 2 toward +x_FG (seed 000 Table 2). GRASP and CLASSIFY close at v0
(so the classifier sees the normal-force increment of a pushing finger); REPUSH and the
hold re-push steps close at v_p x velocity ratio (`hold_repush`); LOOSEN opens at loosen_speed.

Signals (per finger k, sampled by the sensor every 100 ms, read every 25 ms):
    F_k      total measured normal force, sum of the elements' F_z (N)
    |d_i|    element i's centroid displacement per sample, hypot(dx_i, dy_i) (m)
Events driven by displacements (contact by displacement, slip) fire once per new sensor
sample; force thresholds are checked on every tick. Measured, F2 acts on a reading up
to a sample old, so the true force can pass F2 by what the closing since the last sample
adds (the object's stiffness x the distance closed per sample) before the fingers stop.
"""

import dataclasses as dc
import enum
import functools

import numpy as np

from tactile_drake.arm import geometry as geo
from tactile_drake.arm import frames
from tactile_drake.control import finger_rules as rules
from tactile_drake.control.handshake import ArmCommand, FingerStatus
from tactile_drake.control.periodic_step import PeriodicStep
from tactile_drake.control.stiffness import STIFFNESS_CLASSES, UNCLASSIFIED
from tactile_drake.ranges import Range, check_fields, chosen, listed, positive, ranged

CLOSING_DIRECTION_FG = np.array([-1.0, 1.0])  # sign of x_FG motion closing finger 1, 2


class FingerMode(enum.IntEnum):
    STANDBY = 0
    GRASP = 1
    CLASSIFY = 2
    REPUSH = 3
    HOLD = 4
    RELEASE_WATCH = 5
    LOOSEN = 6
    RELEASE_ENDED = 7
    EMERGENCY_STOP = 8
    CARRY_CONTACT = 9  # holding where the object met something during the carry, arm stopped
    PIVOT_HOLD = 10  # holding an object that turns in the pinch while the arm sets it down
    REGRASP_OPEN = 11  # opening to grasp the set-down object again nearer its centre
    REGRASP_OPENED = 12  # open beside it, waiting for the arm to move and start the grasp
    TOO_HEAVY = 13  # holding an object no grip within F2 holds while the arm sets it down
    LET_GO = 14  # opening beside the set-down too heavy object
    GAVE_UP = 15  # open beside it: the transfer ends safely without it
    GRIP_LOST = 16  # the object left the fingers: they stop, the arm halts
    CARRY_RAISE = 17  # holding while the arm backs off and raises the carry
    FORCE_HALT = 18  # the force guard: a force near F2 after the grasp, fingers and arm stop
    UNHOLDABLE = 19  # holding an object that turns with no re-grasp left while it is set down


MODE_STATUS = {
    FingerMode.STANDBY: FingerStatus.STANDBY,
    FingerMode.GRASP: FingerStatus.GRASPING,
    FingerMode.CLASSIFY: FingerStatus.GRASPING,
    FingerMode.REPUSH: FingerStatus.GRASPING,
    FingerMode.HOLD: FingerStatus.GRASPING_ENDED,
    FingerMode.RELEASE_WATCH: FingerStatus.RELEASING,
    FingerMode.LOOSEN: FingerStatus.LOOSENING,
    FingerMode.RELEASE_ENDED: FingerStatus.RELEASE_ENDED,
    FingerMode.EMERGENCY_STOP: FingerStatus.EMERGENCY_STOP,
    FingerMode.CARRY_CONTACT: FingerStatus.CARRY_CONTACT,
    FingerMode.PIVOT_HOLD: FingerStatus.PIVOTING,
    FingerMode.REGRASP_OPEN: FingerStatus.PIVOTING,
    FingerMode.REGRASP_OPENED: FingerStatus.REGRASP_OPENED,
    FingerMode.TOO_HEAVY: FingerStatus.TOO_HEAVY,
    FingerMode.LET_GO: FingerStatus.TOO_HEAVY,
    FingerMode.GAVE_UP: FingerStatus.GAVE_UP,
    FingerMode.GRIP_LOST: FingerStatus.GRIP_LOST,
    FingerMode.CARRY_RAISE: FingerStatus.CARRY_RAISE,
    FingerMode.FORCE_HALT: FingerStatus.EMERGENCY_STOP,
    FingerMode.UNHOLDABLE: FingerStatus.TOO_HEAVY,  # the arm sets it down alike
}
# Modes in which the fingers hold or close on the object: a predicted force limit acts.
GRIPPING_MODES = (FingerMode.GRASP, FingerMode.CLASSIFY, FingerMode.REPUSH,
                  FingerMode.HOLD, FingerMode.RELEASE_WATCH, FingerMode.CARRY_CONTACT,
                  FingerMode.PIVOT_HOLD, FingerMode.TOO_HEAVY, FingerMode.CARRY_RAISE,
                  FingerMode.UNHOLDABLE)
# Modes after the grasp in which the arm moves with the fingers on or near something (the
# lift, the carry, the descent, the return, a set-down, the move to a re-grasp): the force
# guard acts (force_guard halt). Not the opening modes (the arm holds, the force falls).
GUARDED_MODES = (FingerMode.HOLD, FingerMode.RELEASE_WATCH, FingerMode.RELEASE_ENDED,
                 FingerMode.PIVOT_HOLD, FingerMode.REGRASP_OPENED, FingerMode.TOO_HEAVY,
                 FingerMode.CARRY_RAISE, FingerMode.UNHOLDABLE)


@dc.dataclass
class FingerControllerConfig:
    """Parameters (seed 000 Table 2, seed 001 Table I). Lengths m, speeds m/s, forces N.

    Force thresholds compare against each finger's total measured normal force F_k:
        contact_force       contact if any F_k > contact_force
        soft_target_force   F1: a soft object's re-push stops once F_k >= F1
        firm_target_force   medium/hard objects' re-push target (<= F2)
                            (REPUSH compares the target with F_k extrapolated one
                            sample ahead, F_k + (F_k - F_k of the sample before): the
                            reading is up to a sample old; a grip that settles below
                            the target is topped up in HOLD)
        max_force           F2: closing with any F_k >= F2 is an emergency stop while
                            grasping, and ends a hold re-push step
        grip_margin         k: while holding, a finger also re-pushes when F_k < k x T_k,
                            T_k = |sum of its elements' measured shear| (the load the
                            grip carries): steady sliding moves no centroid, so slip
                            alone misses a load that outgrows the grip (0 off). The grip
                            then holds a sudden load k mu times the carried one before
                            it re-pushes (mu the friction coefficient)
        hold_max_force      a hold re-push step starts only while every F_k is below it:
                            F2 minus what one step can add on a hard object, since F is
                            read only once per sample
    Displacement thresholds compare against each element's |d_i| per sample:
        contact_displacement  dr: contact if any |d_i| > dr
        slip_threshold_grasp  dr_G: slip while holding if any |d_i| > dr_G
        slip_threshold_release dr_L: elements with |d_i| > dr_L are candidates; the one
            with the largest F_z is taken to AG and releases if its x_AG < -dr_L.
    Rules (finger_rules.py):
        release             slip_direction (the papers'), force_drop or known_height
        force_drop_fraction force_drop releases once the summed F_k, or the summed shear
                            carried along each finger's shear direction when the watch
                            started, is below (1 - this) x its value then
        believed_place_surface_height_mm  known_height releases at the hand's x_AG at
                            grasp minus this (mm): the nominal scene's table, what a robot
                            without touch believes; never the true scene's
        grip                classified (the papers'), fixed or adaptive
        fixed_grip_force    grip fixed: the grasp force for every object (N). The firm
                            target: the force the classified grip puts on the medium and
                            hard objects, so it holds every object the papers' grip holds,
                            squeezing the soft ones harder
        adaptive_grasp_force  grip adaptive: the force the grasp's re-push closes to,
                            for every object (N); the hold then follows the load
        grip_force_cap      grip adaptive: no hold re-push step starts at or above it
                            (predicted force, N), and each shrinks over
                            force_slowdown_band below it: the measured force's peaks read
                            up to ~20 % under the true ones (median 6 %, over 200 drawn
                            objects), so it stays at 1.4 N, 0.4 N under F2
        adaptive_load_rise  grip adaptive: the commanded hand's rise since the grasp (m)
                            from which the shear is read as the load the grip carries
                            (margin, sliding): before it the fingers, closing along their
                            arcs, press the object into its floor, and shear reads that
        sliding_min_rise    grip adaptive: the normal-force rise (N, both fingers) over
                            which a re-push step tells a sliding contact from a holding one
        sliding_shear_ratio grip adaptive: the contact slides when the summed shear rose
                            by at least this x T / F x that rise (T = mu F follows F;
                            a held object's shear stays at its weight)
        sliding_min_load_rise  grip adaptive: and by at least this (N): a held object's
                            load reads within ~0.01 N of its weight sample to sample
        too_heavy           ignore (the papers') or set_down: sliding within
                            too_heavy_band of the cap while carried sets the object back
                            down and lets go (GAVE_UP, a safe end)
        too_heavy_band      too_heavy set_down: N below the cap that counts as at it
        too_heavy_max_rise  too_heavy set_down: a grip that reached the cap and vanished
                            while the commanded hand had risen at most this since the
                            grasp (m) let a too heavy object slide out through it as the
                            lift began (a heavy object slides on for seconds, the hand
                            rising on)
        grip_lost           ignore (the papers') or stop: either finger's force below
                            contact_force while holding or watching stops the fingers
                            and the arm (GRIP_LOST)
        force_limit         measured (the papers') or predicted: how F2 is enforced
        force_lookahead_samples  force_limit predicted: samples ahead the force is
                            predicted (the reading lags the true force while closing)
        force_slowdown_band force_limit predicted: the closing slows linearly over this
                            much below F2 (N)
        force_limit_margin  force_limit predicted: F2 acts on the measured force at
                            max_force minus this (N): the reading's peaks are up to
                            ~20 % below the true force, which F2 bounds
        force_guard         ignore (the papers') or halt: after the grasp, in the modes
                            the arm moves in (GUARDED_MODES), any F_k at or above
                            max_force - force_limit_margin (with force_limit predicted
                            also the one-sample prediction on a still sample: the rise
                            is an outside load's) stops the fingers closing and halts the
                            arm (FORCE_HALT, the arm told EMERGENCY_STOP); halted, a
                            finger whose force still rises past it opens at loosen_speed;
                            let_go: as halt, but lowering the object onto a support (the
                            descent, a set-down) the fingers open instead
        carry_contact       ignore (the papers'), stop or raise: -x_AG slip while
                            carrying stops the arm, the fingers keep holding (blocked
                            transfer); raise: the arm backs off, raises the carry and
                            goes on (ArmTrajectoryConfig.carry_*)
        carry_contact_samples  carry_contact stop, raise: relaxed samples in a row that
                            show the contact
        carry_clearance     carry_contact stop: the commanded hand's rise since the
                            grasp (m) before -x_AG slip counts as contact: the grip still
                            settles as the object leaves its floor, and a surface the carry
                            meets is met after the whole lift
        first_contact       push (the papers') or wait: while one finger alone is in
                            contact, it waits and the other closes at the grasp speed
                            (pushing with one finger slides a light object away or tips
                            a tall one over), until that one touches or reaches its
                            closing limit
        centring            ignore (the papers') or regrasp: a grasp whose two contacts
                            both lie off the pinch along z_AG (the domes on a curved
                            flank or an edge, which squeezing pushes out of the grip)
                            opens before the lift and grasps again moved toward them
        centring_offset     centring regrasp: the contacts' mean offset (m) along z_AG
                            from the domes' centres beyond which it regrasps
        centring_gain       centring regrasp: the grasp point moves by this times it
        pivot               ignore (the papers') or regrasp: a grasp read to be off the
                            centre of mass is set down and grasped again nearer it
        pivot_offset        pivot regrasp: the offset (m) beyond which the object turns
        pivot_min_rise, pivot_max_rise  pivot regrasp: the commanded hand's rise since
                            the grasp (m) over which the offset is read (the object has
                            left its floor; set down before it is carried far)
        pivot_min_load      pivot regrasp: the weight the shear must carry (N) before
                            the offset is read
        max_regrasps        pivot, centring, turning: re-grasps per transfer at most
        max_regrasp_shift   pivot regrasp: the grasp point moves at most this far per
                            re-grasp (m)
        regrasp_shift_gain  pivot regrasp: the grasp point moves by this times the offset
                            read (below 1: the shear's moment reads the offset larger
                            than it is)
        regrasp_open_distance  pivot regrasp: each finger opens this far (m) before the
                            grasp point moves: clear of a yawed face over the move, and
                            back in contact soon
        set_down_open       pivot regrasp: a set-down opens the fingers once the floor is
                            felt (floor), or only once the arm is back at the grasp point
                            (arrived): a tall object that turned in the grip stands on an
                            edge when the floor is first felt and falls over if let go
                            there; lowered on, the floor turns it back upright in the
                            grip (a hand pressing it into the floor meets the force guard)
        set_down_force_rise pivot regrasp: a rise of F_k per sample (N) with the fingers
                            still that means the floor takes the object being set down
        set_down_settle_samples  pivot regrasp, too heavy, unholdable: the set-down
                            feels the floor from this new sample of it on (the arm's turn
                            from lifting to lowering jolts the grip on the first ones)
        hold_repush         classified (the papers') or fast: the speed of a hold
                            re-push step (finger_rules.py)
        turning             ignore (the papers') or regrasp_higher: an object whose centre
                            of mass's offset grows away from the pinch while carried
                            turns over it (grasped below its centre of mass): set down and
                            grasped again turning_shift higher (finger_rules.py)
        turning_moment      turning regrasp_higher: the growth of the weight's torque
                            about the pinch axis (the shear's moment, N m) away from
                            zero since the grasp's first reading that means it turns
        turning_samples     turning regrasp_higher: still samples in a row that show it
        turning_max_rise    turning regrasp_higher: the commanded hand's rise since the
                            grasp (m) up to which it is read (from pivot_min_rise): the
                            lift, which the set-down retraces
        turning_shift       turning regrasp_higher: how far up (m) the grasp point moves
        turning_top_offset  turning regrasp_higher: a raised grasp whose two contacts end
                            more than this (m) below the domes' centres (x_AG) presses on
                            the object's top edges, and goes back down, once
        out_of_regrasps     carry_on (the papers' and the earlier default) or set_down: a
                            pivot or turning read once max_regrasps are used sets the
                            object down and lets go (UNHOLDABLE; finger_rules.py)
        release_fingers     release slip_direction: either (the papers') or both fingers'
                            slip toward -x_AG releases (finger_rules.py)
        release_load_drop   release slip_direction: also release once the weight the
                            shear carries along gravity has fallen this much (N) below
                            its value when the watch started: the ground pushes the
                            object up into the grip, which a pivoting object shows
                            without slip (0: off, the papers')
        release_settle_samples  the release rule acts from this new sample of the watch
                            for the ground on (the arm's stop at B shakes the grip; 0:
                            from the first, the papers')
    The defaults are the robust rules (grip=adaptive, force_limit=predicted,
    carry_contact=raise, pivot=regrasp, hold_repush=fast, release_settle_samples=5,
    too_heavy=set_down, grip_lost=stop, turning=regrasp_higher, release_fingers=both,
    force_guard=let_go, centring=regrasp, release_load_drop=0.1, first_contact=wait,
    out_of_regrasps=set_down);
    the papers' rules exactly (`paper`) are grip=classified, force_limit=measured,
    carry_contact=ignore, pivot=ignore, hold_repush=classified, release_settle_samples=0,
    too_heavy=ignore, grip_lost=ignore, turning=ignore, release_fingers=either,
    force_guard=ignore, centring=ignore, release_load_drop=0, first_contact=push,
    out_of_regrasps=carry_on.
    """
    period: float = ranged(0.025, 0.001, 1.0, "s")
    grasp_speed: float = positive(0.002, 0.05, "m/s")
    repush_speed: float = positive(0.002, 0.05, "m/s")
    loosen_speed: float = positive(0.002, 0.05, "m/s")
    loosen_distance: float = positive(0.010, 0.05, "m")
    hold_repush_distance: float = positive(0.0002, 0.01, "m")
    contact_force: float = positive(0.05, 10.0, "N")
    contact_displacement: float = positive(0.004e-3, 1e-3, "m")
    soft_target_force: float = positive(0.5, 10.0, "N")
    firm_target_force: float = positive(1.2, 10.0, "N")
    max_force: float = positive(1.8, 10.0, "N")
    hold_max_force: float = positive(1.4, 10.0, "N")
    grip_margin: float = ranged(2.5, 0, 10)  # 0 turns the margin re-push off
    slip_threshold_grasp: float = positive(0.004e-3, 1e-3, "m")
    slip_threshold_release: float = positive(0.004e-3, 1e-3, "m")
    # Open 15 mm wider than a 40 mm object on each side: room for it to stand off the
    # nominal grasping point by 10 mm along the closing direction.
    initial_fingertip_x_FG: list[float] = listed([0.045, -0.045], Range(-0.1, 0.1, "m"), 2,
                                                 names="[finger 1, finger 2] x_FG")
    min_fingertip_separation: float = ranged(2 * geo.DOME_RADIUS, 0, 0.1, "m")
    release: str = chosen("slip_direction", rules.RELEASE_RULES)
    force_drop_fraction: float = ranged(0.5, 0, 1, low_open=True, high_open=True)
    # SceneConfig's nominal default.
    believed_place_surface_height_mm: float = ranged(20.0, 0, 100, "mm")
    grip: str = chosen("adaptive", rules.GRIP_RULES)
    fixed_grip_force: float = positive(1.2, 10.0, "N")
    adaptive_grasp_force: float = positive(0.8, 10.0, "N")
    grip_force_cap: float = positive(1.4, 10.0, "N")
    adaptive_load_rise: float = positive(0.003, 0.05, "m")
    sliding_min_rise: float = positive(0.05, 10.0, "N")
    sliding_shear_ratio: float = ranged(0.5, 0, 1, low_open=True)
    sliding_min_load_rise: float = positive(0.03, 10.0, "N")
    too_heavy: str = chosen("set_down", rules.TOO_HEAVY_RULES)
    too_heavy_band: float = positive(0.1, 10.0, "N")
    too_heavy_max_rise: float = positive(0.03, 0.1, "m")
    grip_lost: str = chosen("stop", rules.GRIP_LOST_RULES)
    force_limit: str = chosen("predicted", rules.FORCE_LIMITS)
    force_lookahead_samples: float = positive(2.0, 10, "samples")
    force_slowdown_band: float = positive(0.6, 10.0, "N")
    force_limit_margin: float = ranged(0.3, 0, 1, "N")
    force_guard: str = chosen("let_go", rules.FORCE_GUARD_RULES)
    carry_contact: str = chosen("raise", rules.CARRY_CONTACT_RULES)
    carry_clearance: float = positive(0.020, 0.1, "m")
    # Two: a heavy object's grip shows one sample of -x_AG slip where the carry starts
    # or turns; a surface the carry meets pushes on sample after sample.
    carry_contact_samples: int = ranged(2, 1, 10, "samples", integer=True)
    first_contact: str = chosen("wait", rules.FIRST_CONTACT_RULES)
    set_down_open: str = chosen("floor", rules.SET_DOWN_OPEN_RULES)
    centring: str = chosen("regrasp", rules.CENTRING_RULES)
    centring_offset: float = positive(0.002, 0.02, "m")
    # A dome of radius r on a cylinder of radius R off its axis by d touches it
    # d r / (r + R) off the pinch: 2 undoes that for R = r (a 20 mm cylinder), less than
    # enough for a wider one (the next grasp reads what is left).
    centring_gain: float = positive(2.0, 5)
    pivot: str = chosen("regrasp", rules.PIVOT_RULES)
    pivot_offset: float = positive(0.003, 0.05, "m")
    pivot_min_rise: float = positive(0.003, 0.05, "m")
    pivot_max_rise: float = positive(0.012, 0.1, "m")
    pivot_min_load: float = positive(0.02, 10.0, "N")
    # Five: a re-grasp moves by 0.85 x an offset the shear's moment reads, which a torque
    # at the patches' limit under-reads, so some objects need four or five.
    max_regrasps: int = ranged(5, 0, 10, integer=True)
    max_regrasp_shift: float = positive(0.015, 0.05, "m")
    regrasp_open_distance: float = positive(0.004, 0.02, "m")
    regrasp_shift_gain: float = positive(0.85, 2)
    set_down_force_rise: float = positive(0.05, 10.0, "N")
    # Three: the jolt of the arm's turn from lifting to lowering shows on the first one or
    # two (a pivot's set-down opened on the first sample, often with the object in the
    # air); 1 is the earlier rule (from the first sample on).
    set_down_settle_samples: int = ranged(3, 1, 50, "samples", integer=True)
    hold_repush: str = chosen("fast", rules.HOLD_REPUSH_RULES)
    # The carry's stop at B rings the grip for a few samples; 0 is the papers'.
    release_settle_samples: int = ranged(5, 0, 50, "samples", integer=True)
    release_fingers: str = chosen("both", rules.RELEASE_FINGERS)
    # The ground's push on a light object is many times its weight (a 4 g cup pressed
    # with 0.3 N); a held heavy one's load reads within ~0.01 N sample to sample.
    release_load_drop: float = ranged(0.1, 0.0, 10.0, "N")
    turning: str = chosen("regrasp_higher", rules.TURNING_RULES)
    # Seven times the reading's noise on a still hand (~2e-5 N m): 0.25 mm of a 60 g
    # object's offset.
    turning_moment: float = positive(1.5e-4, 0.1, "N m")
    turning_samples: int = ranged(2, 1, 10, "samples", integer=True)
    # The lift from the grasping point to A rises 35 mm.
    turning_max_rise: float = positive(0.030, 0.1, "m")
    # Twice the offset of a 60 mm object's centre of mass above a pinch 20 mm up: it then
    # hangs below the new one (stable), as much as it stood above the old.
    turning_shift: float = positive(0.020, 0.05, "m")
    # Measured at the ends of grasps: flat faces 0.0-0.2 mm; raised grasps on top edges
    # 4.6-8.6 mm; faces 2.6 mm below the top edge (the patch cut off above) 0.6-1.6 mm.
    turning_top_offset: float = positive(0.0005, 0.01, "m")
    out_of_regrasps: str = chosen("set_down", rules.OUT_OF_REGRASPS_RULES)

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Raise ScenarioError naming the first field outside its range, ValueError for
        the first rule joining fields that fails (also after YAML loading, which sets
        fields one by one)."""
        check_fields(self, "finger_controller")
        if not self.pivot_min_rise < self.pivot_max_rise:
            raise ValueError("finger controller: need pivot_min_rise < pivot_max_rise, "
                             f"got {self.pivot_min_rise} and {self.pivot_max_rise}")
        if not self.force_limit_margin < self.max_force:
            raise ValueError("finger controller: need force_limit_margin < max_force, "
                             f"got {self.force_limit_margin} and {self.max_force}")
        for name in ("soft_target_force", "fixed_grip_force", "adaptive_grasp_force"):
            if not self.contact_force < getattr(self, name):
                raise ValueError(f"finger controller: need contact_force < {name}")
        if self.adaptive_grasp_force > self.grip_force_cap:
            raise ValueError("finger controller: need adaptive_grasp_force <= "
                             "grip_force_cap")
        for name in ("soft_target_force", "firm_target_force", "hold_max_force",
                     "fixed_grip_force", "grip_force_cap"):
            if getattr(self, name) > self.max_force:
                raise ValueError(f"finger controller: {name} = {getattr(self, name)} N "
                                 f"exceeds max_force F2 = {self.max_force} N")
        x1, x2 = self.initial_fingertip_x_FG
        if not (x1 >= self.min_fingertip_separation / 2
                and x2 <= -self.min_fingertip_separation / 2):
            raise ValueError("finger controller: initial_fingertip_x_FG must put finger 1 "
                             "at x >= +min_fingertip_separation/2 and finger 2 at "
                             f"x <= -min_fingertip_separation/2, got {(x1, x2)}")

    def target_force(self, stiffness_class):
        """Grasp force F_k of the classified grip at which REPUSH stops, for a class
        index (N)."""
        soft = STIFFNESS_CLASSES.index("soft")
        return self.soft_target_force if stiffness_class == soft else self.firm_target_force


# The papers' rules exactly (the `paper` preset): every rule beyond them switched off.
PAPER_RULES = {"grip": "classified", "force_limit": "measured", "carry_contact": "ignore",
               "pivot": "ignore", "hold_repush": "classified", "release_settle_samples": 0,
               "too_heavy": "ignore", "grip_lost": "ignore", "turning": "ignore",
               "release_fingers": "either", "force_guard": "ignore", "centring": "ignore",
               "release_load_drop": 0.0, "first_contact": "push",
               "out_of_regrasps": "carry_on"}


@dc.dataclass(frozen=True)
class FingerControllerState:
    """mode; fingertip_x_FG (2,) target dome-centre x_FG of fingers 1, 2 (m);
    last_sample: the sensor sample value seen last; repush_remaining: m still to close
    in the current hold re-push step; loosen_remaining: m still to open; moved: the
    fingers moved since the last sensor sample (that sample's displacements are then the
    fingers' own doing, not slip); sample_forces, previous_sample_forces (2,): each
    finger's F_k at the last sample and at the one before it (N); slip_AG (2, 3): each
    finger's selected slip in AG at the last tick, zero if none or no new sample (m);
    x_AG_at_grasp: the commanded hand x_AG when the grasp started (m; known_height);
    watch_shear_S (2, 3): each finger's summed measured shear in S when the watch for the
    ground started, release_reference (2,): the grip's load then (N; force_drop);
    moved_before: the fingers moved in the sample interval before the last one (the
    contact patch still relaxes then; carry_contact); offset_before: the centre of
    mass's offset along z_AG read on the last still sample while lifting (m, NaN if none;
    pivot); regrasps: re-grasps so far; grasp_offset_z_AG: how far the arm is to move the
    grasp point along z_AG (m; the output the arm reads), pending_shift the offset read
    when the turning was seen, added to it once the fingers are open; watch_samples: new
    samples seen while watching for the ground (the descent's, or a set-down's);
    probe_force, probe_load: the summed F_k and the load the shear carried on the sample
    before the hold re-push steps since the last verdict started (N, NaN when none is
    pending; grip adaptive), sliding: what
    they showed last (the contact slides); contact_samples: relaxed samples in a row that
    showed a carry contact; turning_reference: the shear's moment about y_AG read first in
    this grasp while carried (N m, NaN before; turning), turning_count: still
    samples in a row since that showed it turning; grasp_offset_x_AG, pending_rise: as
    grasp_offset_z_AG and pending_shift, along x_AG (a re-grasp higher up is negative);
    peak_force: the largest sampled F_k since this grasp started (N; too_heavy);
    watch_load: the weight the shear carried when the watch started (N; release_load_drop);
    turning_undone: a grasp raised by the turning rule closed on nothing, or on the
    object's top edges, and went back down (the rule does not raise it again)."""
    mode: FingerMode
    fingertip_x_FG: np.ndarray
    last_sample: float = -np.inf
    repush_remaining: float = 0.0
    loosen_remaining: float = 0.0
    moved: bool = False
    sample_forces: np.ndarray = dc.field(default_factory=lambda: np.zeros(2))
    previous_sample_forces: np.ndarray = dc.field(default_factory=lambda: np.zeros(2))
    slip_AG: np.ndarray = dc.field(default_factory=lambda: np.zeros((2, 3)))
    x_AG_at_grasp: float = np.nan
    watch_shear_S: np.ndarray = dc.field(default_factory=lambda: np.zeros((2, 3)))
    release_reference: np.ndarray = dc.field(default_factory=lambda: np.zeros(2))
    moved_before: bool = False
    offset_before: float = np.nan
    regrasps: int = 0
    grasp_offset_z_AG: float = 0.0
    pending_shift: float = 0.0
    watch_samples: int = 0
    probe_force: float = np.nan
    probe_load: float = np.nan
    sliding: bool = False
    contact_samples: int = 0
    turning_reference: float = np.nan
    turning_count: int = 0
    grasp_offset_x_AG: float = 0.0
    pending_rise: float = 0.0
    peak_force: float = 0.0
    watch_load: float = np.nan
    turning_undone: bool = False

    @classmethod
    def initial(cls, config):
        return cls(FingerMode.STANDBY, np.array(config.initial_fingertip_x_FG, float))

    @property
    def status(self):
        """The FingerStatus the arm is told."""
        return MODE_STATUS[self.mode]

    @property
    def classify_request(self):
        """True while waiting for the stiffness class."""
        return self.mode == FingerMode.CLASSIFY


@dc.dataclass(frozen=True)
class FingerControllerInputs:
    """element_forces (2, N, 3) N; displacements (2, N, 2) m, per sample, along x_E, y_E;
    sample: sensor sample index or time (a change means a new sample);
    stiffness_class: UNCLASSIFIED or index into STIFFNESS_CLASSES; velocity_ratio;
    arm_command: ArmCommand; R_AG_FG (3, 3); finger_joint_angles (2, 3) rad;
    p_AG_FG (3,): the arm's commanded FG origin in AG (m)."""
    element_forces: np.ndarray
    displacements: np.ndarray
    sample: float
    stiffness_class: int
    velocity_ratio: float
    arm_command: ArmCommand
    R_AG_FG: np.ndarray
    finger_joint_angles: np.ndarray
    p_AG_FG: np.ndarray


def select_slip_AG(displacements, element_forces, theta, phi, joint_angles, mount,
                   R_AG_FG, threshold):
    """Seed 000 §IV: among one finger's elements with |d_i| > threshold, the one with the
    largest measured F_z, its displacement expressed in AG (3,), m; zeros if none slip."""
    slipping = np.flatnonzero(np.hypot(displacements[:, 0], displacements[:, 1])
                              > threshold)
    if slipping.size == 0:
        return np.zeros(3)
    i = slipping[np.argmax(element_forces[slipping, 2])]
    return frames.element_displacements_to_AG(
        displacements[i:i + 1], theta[i:i + 1], phi[i:i + 1], joint_angles, mount,
        R_AG_FG)[0]


def element_positions_S(theta, phi):
    """(N, 3): the elements' centres on the dome in S (m), from their angles (rad)."""
    return geo.DOME_RADIUS * frames.directions_S(theta, phi)


def summed_shear_S(element_forces, theta, phi):
    """(2, 3): each finger's summed measured element shear, in S (N)."""
    return np.array([frames.element_vectors_to_S(f[:, :2], theta, phi).sum(axis=0)
                     for f in element_forces])


def carried_shear(element_forces, theta, phi):
    """T_k (2,): magnitude of each finger's summed measured element shear, in S (N)."""
    return np.array([np.linalg.norm(s) for s in summed_shear_S(element_forces, theta, phi)])


def grip_shear_wrench_AG(element_forces, theta, phi, p_S, finger_joint_angles, R_AG_FG):
    """(moment (3,) N m, force (3,) N): both fingers' measured element shear in AG, the
    moment about each dome's centre summed (p_S (N, 3): the elements' positions on the
    dome, m). A sphere's normal forces pass through its centre, so the shear alone
    carries the moment."""
    moment, force = np.zeros(3), np.zeros(3)
    for k, R_AG_S in enumerate(dome_rotations_AG_S(finger_joint_angles, R_AG_FG)):
        f_S = frames.element_vectors_to_S(element_forces[k, :, :2], theta, phi)
        force = force + R_AG_S @ f_S.sum(axis=0)
        moment = moment + R_AG_S @ np.cross(p_S, f_S).sum(axis=0)
    return moment, force


def contact_offsets_AG(element_forces, p_S, finger_joint_angles, R_AG_FG):
    """(2, 3): each finger's contact point, the elements' positions on the dome p_S (N, 3)
    weighted by their measured normal force, as an offset in AG from the dome's centre
    (m; NaN without a contact force). A flat face meets a dome where its normal does, on
    the pinch; a curved flank or an edge off the pinch meets it off it along z_AG, and an
    object's top edge below the dome's centre meets it below it (+x_AG)."""
    offsets = np.full((2, 3), np.nan)
    for k, R_AG_S in enumerate(dome_rotations_AG_S(finger_joint_angles, R_AG_FG)):
        weights = np.maximum(element_forces[k, :, 2], 0.0)
        if weights.sum() > 0.0:
            offsets[k] = R_AG_S @ (weights @ p_S / weights.sum())
    return offsets


def dome_rotations_AG_S(finger_joint_angles, R_AG_FG):
    """Each finger's dome frame S in AG, R_AG_S (3, 3), in FINGER_NAMES order, from its
    joint angles (2, 3) rad and the hand's R_AG_FG."""
    return [frames.R_AG_S(R_AG_FG, geo.FINGER_MOUNT_ANGLES[finger], finger_joint_angles[k])
            for k, finger in enumerate(geo.FINGER_NAMES)]


def _remaining(distance):
    """A distance still to travel (m), with floating-point leftovers below 1 nm zeroed."""
    return distance if distance > 1e-9 else 0.0


class Readings:
    """What one tick knows: the state it starts from, its inputs and config, and every
    quantity the rules read, each derived here and computed at its first use. An input
    is read from its port only when a rule reads it (`inputs` is RecordedInputs in the
    system), so a tick between sensor samples reads the sample index and the arm's
    command and little else, and an idle one is skipped (periodic_step.py)."""

    def __init__(self, state, inputs, config, element_theta, element_phi, element_p_S):
        self.state, self.inputs, self.config = state, inputs, config
        self.theta, self.phi, self.p_S = element_theta, element_phi, element_p_S
        self.dt = config.period
        self.new_sample = inputs.sample != state.last_sample
        # still: the fingers did not move during the sample interval, so the sample's
        # displacements are the object's, not the fingers' own push spreading the patch
        # (re-pushing on those would feed back on itself). relaxed: nor during the one
        # before, over which the patch still relaxes from that push.
        self.still = self.new_sample and not state.moved
        self.relaxed = self.still and not state.moved_before
        self.predicting = config.force_limit == "predicted"
        if self.new_sample:
            self.sample_forces = self.forces
            self.previous_sample_forces = state.sample_forces
        else:
            self.sample_forces = state.sample_forces
            self.previous_sample_forces = state.previous_sample_forces

    @functools.cached_property
    def forces(self):
        """F_k (2,): each finger's total measured normal force now (N)."""
        return self.inputs.element_forces[:, :, 2].sum(axis=1)

    @functools.cached_property
    def magnitudes(self):
        """|d_i| (2, N): each element's centroid displacement over the last sample (m)."""
        d = self.inputs.displacements
        return np.hypot(d[..., 0], d[..., 1])

    @functools.cached_property
    def slip_AG(self):
        """(2, 3): each finger's selected slip in AG on a new sample, zero if none (m)."""
        slip_AG = np.zeros((2, 3))
        if not self.new_sample:
            return slip_AG
        config, inputs = self.config, self.inputs
        slipping = self.magnitudes > config.slip_threshold_release
        for k, finger in enumerate(geo.FINGER_NAMES):
            if slipping[k].any():  # the arm's frame chain only for a finger that slips
                slip_AG[k] = select_slip_AG(
                    inputs.displacements[k], inputs.element_forces[k], self.theta,
                    self.phi, inputs.finger_joint_angles[k],
                    geo.FINGER_MOUNT_ANGLES[finger], inputs.R_AG_FG,
                    config.slip_threshold_release)
        return slip_AG

    @functools.cached_property
    def shear_S(self):
        """(2, 3): each finger's summed measured shear in S now (N)."""
        return summed_shear_S(self.inputs.element_forces, self.theta, self.phi)

    @functools.cached_property
    def load(self):
        """The weight the grip's shear carries now: both fingers' measured shear along
        x_AG, down (N). Not |shear|: an off-pole patch on a soft object reads a sideways
        shear that no force on the object balances."""
        inputs = self.inputs
        return float(grip_shear_wrench_AG(inputs.element_forces, self.theta, self.phi,
                                          self.p_S, inputs.finger_joint_angles,
                                          inputs.R_AG_FG)[1][0])

    @functools.cached_property
    def setpoint(self):
        """(grasp force F_k to reach and hold (N), re-push velocity ratio) of the grip."""
        config, inputs = self.config, self.inputs
        return rules.grip_setpoint(config.grip, config.target_force(inputs.stiffness_class),
                                   config.fixed_grip_force, inputs.velocity_ratio,
                                   config.adaptive_grasp_force)

    @property
    def grasp_force(self):
        """The grasp force the fingers close to and hold (N)."""
        return self.setpoint[0]

    @property
    def grasp_force_known(self):
        """Whether the grasp force is known: a classified grip's once the class is."""
        return (self.config.grip != "classified"
                or self.inputs.stiffness_class != UNCLASSIFIED)

    @functools.cached_property
    def forces_ahead(self):
        """F_k (2,) a sample ahead: F2 bounds it when predicting (N)."""
        if self.predicting:
            return rules.predicted_force(self.sample_forces, self.previous_sample_forces,
                                         self.config.force_lookahead_samples)
        return 2.0 * self.sample_forces - self.previous_sample_forces

    @property
    def loaded(self):
        """Grip adaptive: the arm carries the object risen adaptive_load_rise, so the
        shear is the load the grip carries."""
        return self.carrying and self.rise >= self.config.adaptive_load_rise

    @functools.cached_property
    def contact_offsets_AG(self):
        """(2, 3) m: each finger's contact point from its dome's centre."""
        inputs = self.inputs
        return contact_offsets_AG(inputs.element_forces, self.p_S,
                                  inputs.finger_joint_angles, inputs.R_AG_FG)

    @property
    def carrying(self):
        """The arm carries the held object (lifting it, or moving it to B)."""
        return self.inputs.arm_command == ArmCommand.NONE

    @functools.cached_property
    def rise(self):
        """The commanded hand's rise since the grasp started (m)."""
        return self.state.x_AG_at_grasp - self.inputs.p_AG_FG[0]

    def closing(self, speed):
        """Both fingers closing at `speed` (m/s) this tick: the distance each closes (m)."""
        return np.full(2, speed * self.dt)


MIN_STEP_SHARE = 0.1  # grip adaptive: the shortest hold re-push step, x its distance
_HELD = np.zeros(2)  # the fingers stay where they are (never modified: a step's arrays
                     # are new or shared read-only, periodic_step.py)


def _standby(r):
    """STANDBY, REGRASP_OPENED: wait for the arm to start the grasp."""
    if r.inputs.arm_command == ArmCommand.START_GRASP:
        return _grasp_closing(r, {"x_AG_at_grasp": float(r.inputs.p_AG_FG[0]),
                                  "offset_before": np.nan, "watch_samples": 0,
                                  "sliding": False, "probe_force": np.nan,
                                  "probe_load": np.nan, "turning_reference": np.nan,
                                  "turning_count": 0, "peak_force": 0.0})
    return r.state.mode, _HELD, {}


def _grasp(r):
    """GRASP: close at v0 until contact, read by force or displacement on a new sample."""
    config = r.config
    if _closed_on_nothing(r):
        return _nothing_between(r)
    if r.new_sample and (r.forces.max() > config.contact_force
                         or r.magnitudes.max() > config.contact_displacement):
        if config.grip != "fixed":
            return FingerMode.CLASSIFY, r.closing(config.grasp_speed), {}
        return _repush_closing(r)
    return _grasp_closing(r, {})


def _grasp_closing(r, changes):
    return FingerMode.GRASP, r.closing(r.config.grasp_speed), changes


def _classify(r):
    """CLASSIFY: close at v0, so that the classifier sees a pushing finger's force rise,
    until the stiffness class is latched."""
    if r.inputs.stiffness_class != UNCLASSIFIED:
        return _repush_closing(r)
    return FingerMode.CLASSIFY, r.closing(r.config.grasp_speed), {}


def _repush(r):
    """REPUSH: close at v_p x the velocity ratio, each finger until its force a sample
    ahead reaches the grasp force; then hold (the hold's re-push acts on that tick)."""
    if _closed_on_nothing(r):
        return _nothing_between(r)
    ended = bool(np.all(r.forces_ahead >= r.grasp_force))
    # A raised grasp on the object's top edges: read as it ends, or once both fingers
    # have closed to their limit short of the grasp force (the edges slip away below).
    at_limit = bool(r.new_sample and _at_closing_limit(r).all())
    if (ended or at_limit) and _raised(r) and (at_limit or _on_top_edges(r)):
        return _back_down(r)
    if ended:
        shift = _centring_shift(r)
        if shift != 0.0:
            return FingerMode.PIVOT_HOLD, _HELD, {"repush_remaining": 0.0,
                                                  "pending_shift": shift}
        return _hold_repush(r, FingerMode.HOLD, _hold_repushing(r), {})
    return _repush_closing(r)


def _centring_shift(r):
    """centring regrasp, as the grasp ends: the move of the grasp point along z_AG (m)
    toward both contacts lying off the pinch on one side, 0 if they do not (or no
    re-grasp is left)."""
    config = r.config
    if config.centring != "regrasp" or not _regrasp_left(r):
        return 0.0
    offsets = r.contact_offsets_AG[:, 2]
    if not rules.off_the_pinch(offsets, config.centring_offset):
        return 0.0
    return _grasp_shift(r, config.centring_gain * np.mean(offsets))


def _grasp_shift(r, shift):
    """A re-grasp's move of the grasp point along z_AG (m), at most max_regrasp_shift."""
    limit = r.config.max_regrasp_shift
    return float(np.clip(shift, -limit, limit))


def _regrasp_left(r):
    """A re-grasp of the max_regrasps is left."""
    return r.state.regrasps < r.config.max_regrasps


def _raised(r):
    """The turning rule raised this grasp (once: not undone) and a re-grasp is left."""
    state = r.state
    return bool(state.grasp_offset_x_AG < 0.0 and not state.turning_undone
                and _regrasp_left(r))


def _on_top_edges(r):
    """Both contacts lie below the domes' centres by more than turning_top_offset along
    x_AG: the domes press on the object's top edges (a raise above a short object)."""
    return rules.below_the_domes(r.contact_offsets_AG[:, 0], r.config.turning_top_offset)


def _repush_closing(r):
    config = r.config
    if config.first_contact == "wait":
        # Until the other finger touches, or closes to its limit short of an object
        # standing off the middle: then the first one pushes it over, as the papers'.
        touching = r.forces >= config.contact_force
        if touching.any() and not (touching | _at_closing_limit(r)).all():
            return FingerMode.REPUSH, np.where(touching, 0.0, config.grasp_speed * r.dt), {}
    speed = config.repush_speed * r.setpoint[1]
    return FingerMode.REPUSH, np.where(r.forces_ahead < r.grasp_force, speed * r.dt,
                                       0.0), {}


def _hold(r):
    """HOLD: re-push on slip, a short shear margin or a relaxed grip; end the hold on the
    arm's release, a carry contact or a pivot."""
    state, config, inputs = r.state, r.config, r.inputs
    # On still samples, not only relaxed ones: a turning object slips, and the hold
    # re-pushes on every other sample, so no sample is relaxed while it turns.
    offset = _offset_read(r)
    changes = {"offset_before": offset} if r.still else {}
    changes.update(_probe_verdict(r))
    if _grip_lost(r):
        mode = FingerMode.GAVE_UP if _slid_out_at_the_cap(r) else FingerMode.GRIP_LOST
        return mode, _HELD, {**changes, "repush_remaining": 0.0}
    if inputs.arm_command == ArmCommand.START_RELEASE:
        if config.release == "slip_direction" and config.release_load_drop > 0.0:
            changes["watch_load"] = r.load
        if config.release == "force_drop":
            changes["watch_shear_S"] = r.shear_S
            changes["release_reference"] = rules.grip_load(r.forces, r.shear_S, r.shear_S)
        return _hold_repush(r, FingerMode.RELEASE_WATCH, _watch_repushing(r), changes)
    # `r.relaxed and` first: the hand's position is read only on a relaxed sample, so an
    # idle tick between samples reads nothing that moves and is skipped.
    if config.carry_contact != "ignore" and r.new_sample:
        hit = r.relaxed and rules.carry_contact(r.slip_AG, config.slip_threshold_release,
                                                r.relaxed, r.carrying, r.rise,
                                                config.carry_clearance)
        changes["contact_samples"] = state.contact_samples + 1 if hit else 0
        if changes["contact_samples"] >= config.carry_contact_samples:
            mode = (FingerMode.CARRY_CONTACT if config.carry_contact == "stop"
                    else FingerMode.CARRY_RAISE)
            return mode, _HELD, {**changes, "repush_remaining": 0.0, "contact_samples": 0}
    if rules.pivoting(offset, state.offset_before, config.pivot_offset):
        shift = _grasp_shift(r, config.regrasp_shift_gain * offset)
        return _set_down(r), _HELD, {**changes, "repush_remaining": 0.0,
                                     "pending_shift": shift}
    if config.turning != "ignore" and r.still:
        changes.update(_turning(r))
        if changes["turning_count"] >= config.turning_samples:
            return _set_down(r), _HELD, {**changes, "repush_remaining": 0.0,
                                         "turning_count": 0,
                                         "pending_rise": -config.turning_shift}
    # Sliding is read while the hand lifts the object off its floor (below the carry's
    # clearance); beyond, a surface the carry meets can make the shear follow the force.
    sliding = (changes.get("sliding", r.state.sliding) and r.new_sample and r.carrying
               and r.rise < config.carry_clearance)
    if (config.too_heavy == "set_down" and sliding
            and rules.too_heavy(sliding, r.forces, config.grip_force_cap,
                                config.too_heavy_band, r.carrying)):
        return FingerMode.TOO_HEAVY, _HELD, {**changes, "repush_remaining": 0.0}
    return _hold_repush(r, FingerMode.HOLD, _hold_repushing(r) or sliding, changes)


def _turning(r):
    """turning regrasp_higher, on a still HOLD sample: the state fields it changes (the
    grasp's first offset read while carried, the samples in a row showing it turn)."""
    state, config, inputs = r.state, r.config, r.inputs
    # Once: grasped turning_shift higher, the object hangs below the pinch, and a swing
    # (the carry starting or turning) moves the offset without turning it over.
    # Only while lifting (the set-down retraces the lift; from the carry to B its
    # straight line to the grasp point could sweep the object through a table).
    if not (r.carrying and _reads_turning(r)
            and state.grasp_offset_x_AG == 0.0 and not state.turning_undone
            and config.pivot_min_rise <= r.rise <= config.turning_max_rise):
        return {"turning_count": 0}
    moment, force = grip_shear_wrench_AG(inputs.element_forces, r.theta, r.phi, r.p_S,
                                         inputs.finger_joint_angles, inputs.R_AG_FG)
    if not force[0] >= config.pivot_min_load:
        return {"turning_count": 0}
    # The weight's torque m g d about the pinch axis (y_AG): the moment, not the offset
    # d, whose reading's noise grows as 1 / m g (the moment's is ~2e-5 N m).
    if np.isnan(state.turning_reference):
        return {"turning_reference": float(moment[1]), "turning_count": 0}
    turns = rules.turning_over(float(moment[1]), state.turning_reference,
                               config.turning_moment)
    return {"turning_count": state.turning_count + 1 if turns else 0}


def _reads_turning(r):
    """Whether the pivot and turning rules read this grasp: a re-grasp is left, or,
    out_of_regrasps set_down, none is (a read then sets the object down to let go)."""
    return _regrasp_left(r) or r.config.out_of_regrasps == "set_down"


def _set_down(r):
    """The mode a pivot or turning read sets the object down in: PIVOT_HOLD to grasp it
    again, or UNHOLDABLE with no re-grasp left (let go: no grasp point found holds it)."""
    if _regrasp_left(r):
        return FingerMode.PIVOT_HOLD
    return FingerMode.UNHOLDABLE


def _probe_verdict(r):
    """Grip adaptive, on a still sample after hold re-push steps: whether the contact
    slides (the state fields it changes; none while the normal force has risen too
    little to tell)."""
    state, config = r.state, r.config
    if config.grip != "adaptive" or not r.still or np.isnan(state.probe_force):
        return {}
    if not r.loaded:  # steps begun before the load was read say nothing
        return {"probe_force": np.nan, "probe_load": np.nan}
    slides = rules.contact_slides(float(np.sum(r.forces)), r.load, state.probe_force,
                                  state.probe_load, config.sliding_min_rise,
                                  config.sliding_shear_ratio, config.sliding_min_load_rise)
    if slides is None:
        return {}
    return {"sliding": slides, "probe_force": np.nan, "probe_load": np.nan}


def _slid_out_at_the_cap(r):
    """too_heavy set_down: the grip vanished as the hand lifted the object off its floor
    (the commanded hand risen at most too_heavy_max_rise; the arm's tracking lags it) after
    it reached the cap: the object slid down through a grip at its limit; too heavy, it
    is left where it stands (GAVE_UP: the arm halts; a set-down would bring the fingers
    down onto it)."""
    config = r.config
    return bool(config.too_heavy == "set_down" and r.carrying
                and r.rise <= config.too_heavy_max_rise
                and r.state.peak_force >= config.grip_force_cap - config.too_heavy_band)


def _closed_on_nothing(r):
    """grip_lost stop, grasping: both fingertips have closed to their limit
    (min_fingertip_separation) and neither feels the contact force on a new sample: the
    object is not between them (pushed away by the first finger to touch it), and the
    grasp would wait for a force that never comes."""
    return bool(r.config.grip_lost == "stop" and r.new_sample
                and _at_closing_limit(r).all() and r.forces.max() < r.config.contact_force)


def _nothing_between(r):
    """Closed on nothing: a grasp the turning rule raised went over the object's top (it
    stands where it was set down), so it goes back down; otherwise the grip is lost (the
    object was pushed away)."""
    if _raised(r):
        return _back_down(r)
    return FingerMode.GRIP_LOST, _HELD, {}


def _back_down(r):
    """A raised grasp that went over the object's top goes back down to where it grasped
    before, as a re-grasp, once (turning_undone)."""
    return FingerMode.PIVOT_HOLD, _HELD, {"pending_rise": -r.state.grasp_offset_x_AG,
                                          "turning_undone": True}


def _at_closing_limit(r):
    """(2,) bool: each fingertip closed to its limit, min_fingertip_separation / 2 from
    FG's centre."""
    half_gap, x = r.config.min_fingertip_separation / 2, r.state.fingertip_x_FG
    return np.array([x[0] <= half_gap + 1e-9, x[1] >= -half_gap - 1e-9])


def _grip_lost(r):
    """grip_lost stop: the object has left the fingers (read on a new sample)."""
    return (r.config.grip_lost == "stop" and r.new_sample
            and rules.grip_vanished(r.forces, r.config.contact_force))


def _hold_repushing(r):
    """Whether a hold re-push step starts (read on a new sample): the grip has relaxed
    below the grasp force (seed 001), or, for a grip that re-pushes on slip, an element
    slipped (seed 000 §IV step 3) or the grip is short of its shear margin. The margin is
    force-based, so the fingers' own motion does not blind it: read still or not."""
    config = r.config
    if not r.new_sample:
        return False
    if r.grasp_force_known and np.any(r.forces < r.grasp_force):
        return True
    if not rules.repushes_on_slip(config.grip):
        return False
    slipped = (r.still and r.magnitudes.max() > config.slip_threshold_grasp
               and not (config.carry_contact != "ignore" and rules.watching_carry(
                   r.carrying, r.rise, config.carry_clearance, r.slip_AG,
                   config.slip_threshold_release)))
    if config.grip == "adaptive":  # the margin on the weight carried, once it is
        return slipped or (r.loaded and _short_of_margin(r))
    return slipped or np.any(r.forces < config.grip_margin * carried_shear(
        r.inputs.element_forces, r.theta, r.phi))


def _short_of_margin(r):
    """Grip adaptive: either F_k below grip_margin x half the weight the shear carries
    along gravity (steady sliding moves no centroid: slip alone misses a load that
    outgrows the grip)."""
    return bool(np.any(r.forces < r.config.grip_margin * r.load / 2))


def _watch_repushing(r):
    """Whether a re-push step starts while watching for the ground: on slip toward +x_AG
    (the object sliding out of the grip), or, grip adaptive, a grip short of its margin
    (a grip creeping open as the object slides steadily, which no centroid shows; the
    ground taking the weight lowers the load instead). Other slip would move the fingers
    and so blind the next samples, where the ground contact shows."""
    if not (rules.repushes_on_slip(r.config.grip) and r.new_sample):
        return False
    return bool((r.still and np.any(r.slip_AG[:, 0] > r.config.slip_threshold_release))
                or (r.config.grip == "adaptive" and _short_of_margin(r)))


def _hold_repush(r, mode, repushing, changes):
    """A hold re-push step in `mode` (HOLD or RELEASE_WATCH): started where `repushing`
    while every F_k is below the hold limit, then closed by its distance. The adaptive
    grip's limit is its cap, its step shrinks near it, and the sample a step starts on
    is kept for the verdict on sliding (_probe_verdict)."""
    config = r.config
    repush = changes.get("repush_remaining", r.state.repush_remaining)
    adaptive = config.grip == "adaptive"
    limit = config.grip_force_cap if adaptive else config.hold_max_force
    predicted = r.forces_ahead if r.predicting else r.forces
    if repushing and predicted.max() < limit:
        repush = config.hold_repush_distance
        if adaptive:  # a step too short to tell anything leaves the fingers still
            repush *= rules.step_scale(predicted, limit, config.force_slowdown_band)
            repush = repush if repush >= MIN_STEP_SHARE * config.hold_repush_distance \
                else 0.0
            if r.loaded and np.isnan(changes.get("probe_force", r.state.probe_force)):
                changes = {**changes, "probe_force": float(np.sum(r.forces)),
                           "probe_load": r.load}
    if repush > 0.0:
        speed = config.repush_speed * rules.hold_repush_ratio(config.hold_repush,
                                                              r.setpoint[1])
        close = np.full(2, min(speed * r.dt, repush))
        repush = _remaining(repush - close[0])
    else:
        close = _HELD
    return mode, close, {**changes, "repush_remaining": repush}


def _release_watch(r):
    """RELEASE_WATCH: the release rule, from the release_settle_samples-th new sample of
    the watch on, starts the loosening; until then only slip out of the grip re-pushes."""
    config = r.config
    watch_samples = r.state.watch_samples + int(r.new_sample)
    changes = {"watch_samples": watch_samples}
    if _grip_lost(r):
        return FingerMode.GRIP_LOST, _HELD, {**changes, "repush_remaining": 0.0}
    if watch_samples >= config.release_settle_samples and _release(r):
        return _opening(r, FingerMode.LOOSEN, config.loosen_distance,
                        {**changes, "repush_remaining": 0.0})
    return _hold_repush(r, FingerMode.RELEASE_WATCH, _watch_repushing(r), changes)


def _release(r):
    """Whether the configured release rule fires on this RELEASE_WATCH tick."""
    state, config = r.state, r.config
    if config.release == "force_drop":
        return r.new_sample and rules.force_drop_release(
            rules.grip_load(r.forces, r.shear_S, state.watch_shear_S),
            state.release_reference, config.force_drop_fraction)
    if config.release == "known_height":
        return rules.known_height_release(r.inputs.p_AG_FG[0], state.x_AG_at_grasp,
                                          config.believed_place_surface_height_mm * 1e-3)
    slipped = r.still and rules.slip_direction_release(r.slip_AG,
                                                       config.slip_threshold_release,
                                                       config.release_fingers)
    return slipped or bool(config.release_load_drop > 0.0 and r.new_sample
                           and rules.load_dropped(r.load, r.state.watch_load,
                                                  config.release_load_drop))


def _loosen(r):
    """LOOSEN, REGRASP_OPEN: open at loosen_speed by the distance left."""
    return _opening(r, r.state.mode, r.state.loosen_remaining, {})


def _opening(r, mode, loosen, changes):
    """Open by what is left of `loosen` (m) this tick; once open, LOOSEN ends the release
    and REGRASP_OPEN moves the grasp offset by the shift read (the arm may move now)."""
    close = np.full(2, -min(r.config.loosen_speed * r.dt, loosen))
    loosen = _remaining(loosen + close[0])
    changes = {**changes, "loosen_remaining": loosen}
    if loosen == 0.0 and mode == FingerMode.LOOSEN:
        mode = FingerMode.RELEASE_ENDED
    elif loosen == 0.0 and mode == FingerMode.LET_GO:
        mode = FingerMode.GAVE_UP
    elif loosen == 0.0:
        state = r.state
        mode = FingerMode.REGRASP_OPENED
        changes.update(regrasps=state.regrasps + 1, pending_shift=0.0,
                       grasp_offset_z_AG=state.grasp_offset_z_AG + state.pending_shift)
        if state.pending_rise != 0.0:  # (the papers' never: their output stays as it was)
            changes.update(pending_rise=0.0,
                           grasp_offset_x_AG=state.grasp_offset_x_AG + state.pending_rise)
    return mode, close, changes


def _pivot_hold(r):
    """PIVOT_HOLD: hold while the arm sets the object down; open on the arm's REGRASP or
    once the floor is felt first."""
    config = r.config
    felt, changes = _floor_felt(r)
    if r.inputs.arm_command == ArmCommand.REGRASP or (config.set_down_open == "floor"
                                                      and felt):
        return _opening(r, FingerMode.REGRASP_OPEN, _regrasp_opening(r), changes)
    return FingerMode.PIVOT_HOLD, _HELD, changes


def _regrasp_opening(r):
    """How far the fingers open before the grasp point moves (m): regrasp_open_distance,
    or, before a move down, back to their initial opening (closed on nothing, the domes
    would come down on the object's top)."""
    config, x = r.config, r.state.fingertip_x_FG
    if r.state.pending_rise <= 0.0:
        return config.regrasp_open_distance
    x1, x2 = config.initial_fingertip_x_FG
    return float(max(x1 - x[0], x[1] - x2, config.regrasp_open_distance))


def _too_heavy(r):
    """TOO_HEAVY, UNHOLDABLE: hold while the arm sets the object down; let go on the
    arm's REGRASP (it is where the object was grasped) or once the floor is felt first."""
    felt, changes = _floor_felt(r)
    if r.inputs.arm_command == ArmCommand.REGRASP or felt:
        return _opening(r, FingerMode.LET_GO, r.config.loosen_distance, changes)
    return r.state.mode, _HELD, changes


def _floor_felt(r):
    """A set-down meets the object's floor (finger_rules.floor_felt, on a new sample)
    from the set-down's set_down_settle_samples-th new sample on, once the commanded hand
    is back within pivot_max_rise above where it grasped: the arm's turn from lifting to
    lowering jolts the grip alike (-x_AG slip, a force step) on the first samples, and
    higher up with the object in the air. (A set-down the pivot starts is within it.)
    Returns (felt, {"watch_samples": new samples of the set-down so far})."""
    config = r.config
    samples = r.state.watch_samples + int(r.new_sample)
    felt = bool(r.new_sample and samples >= config.set_down_settle_samples
                and rules.floor_felt(r.slip_AG, config.slip_threshold_release, r.still,
                                     r.sample_forces, r.previous_sample_forces,
                                     config.set_down_force_rise)
                and (config.turning == "ignore" or r.rise <= config.pivot_max_rise))
    return felt, {"watch_samples": samples}


def _carry_raise(r):
    """CARRY_RAISE: hold until the arm backs off and raises the carry (AVOID)."""
    if r.inputs.arm_command == ArmCommand.AVOID:
        return FingerMode.HOLD, _HELD, {}
    return FingerMode.CARRY_RAISE, _HELD, {}


def _release_ended(r):
    """RELEASE_ENDED: stand by once the arm returns."""
    if r.inputs.arm_command == ArmCommand.RETURN:
        return FingerMode.STANDBY, _HELD, {}
    return FingerMode.RELEASE_ENDED, _HELD, {}


def _force_halt(r):
    """FORCE_HALT: final, the fingers held; a finger whose force rose on the last sample
    and stands at or above the guard's limit opens at loosen_speed until the next one."""
    config = r.config
    rising = ((r.sample_forces > r.previous_sample_forces)
              & (r.sample_forces >= config.max_force - config.force_limit_margin))
    return FingerMode.FORCE_HALT, np.where(rising, -config.loosen_speed * r.dt, 0.0), {}


def _final(r):
    """EMERGENCY_STOP, CARRY_CONTACT, GAVE_UP, GRIP_LOST: stay where the fingers are."""
    return r.state.mode, _HELD, {}


def _offset_read(r):
    """The centre of mass's offset along z_AG read on this HOLD tick (m; NaN where the
    pivot rule does not read it: not still, not lifting within its rise window, or no
    re-grasps left with out_of_regrasps carry_on)."""
    config, inputs = r.config, r.inputs
    if not (config.pivot == "regrasp" and r.still and _reads_turning(r) and r.carrying):
        return np.nan
    if not config.pivot_min_rise <= r.rise <= config.pivot_max_rise:
        return np.nan
    moment, force = grip_shear_wrench_AG(inputs.element_forces, r.theta, r.phi, r.p_S,
                                         inputs.finger_joint_angles, inputs.R_AG_FG)
    return rules.centre_of_mass_offset(moment, force, config.pivot_min_load)


# One handler per mode: handler(readings) -> (mode, closing distance of each finger this
# tick (2,) m, negative opens, {state field: new value} for the fields it changes).
HANDLERS = {
    FingerMode.STANDBY: _standby,
    FingerMode.GRASP: _grasp,
    FingerMode.CLASSIFY: _classify,
    FingerMode.REPUSH: _repush,
    FingerMode.HOLD: _hold,
    FingerMode.RELEASE_WATCH: _release_watch,
    FingerMode.LOOSEN: _loosen,
    FingerMode.RELEASE_ENDED: _release_ended,
    FingerMode.EMERGENCY_STOP: _final,
    FingerMode.CARRY_CONTACT: _final,
    FingerMode.PIVOT_HOLD: _pivot_hold,
    FingerMode.REGRASP_OPEN: _loosen,
    FingerMode.REGRASP_OPENED: _standby,
    FingerMode.TOO_HEAVY: _too_heavy,
    FingerMode.LET_GO: _loosen,
    FingerMode.GAVE_UP: _final,
    FingerMode.GRIP_LOST: _final,
    FingerMode.CARRY_RAISE: _carry_raise,
    FingerMode.FORCE_HALT: _force_halt,
    FingerMode.UNHOLDABLE: _too_heavy,
}


def _force_limit(r, mode, close, changes):
    """F2 on the closing the mode's handler asked for, in every mode (mode, close,
    changes). Predicted: while grasping the closing slows over a band below F2, and a
    finger predicted past it a sample ahead opens. Measured: closing with any F_k >= F2
    ends a hold re-push step, and is an emergency stop while grasping."""
    config = r.config
    if r.predicting and mode in GRIPPING_MODES:
        limit = config.max_force - config.force_limit_margin
        if mode in (FingerMode.GRASP, FingerMode.CLASSIFY, FingerMode.REPUSH):
            close = close * rules.closing_scale(r.forces_ahead, limit,
                                                config.force_slowdown_band)
        # Opening acts on the one-sample prediction: the rise a finished re-push step
        # showed does not go on for two samples, and opening on it cycles the grip.
        close = np.where(rules.passes_limit(rules.predicted_force(
            r.sample_forces, r.previous_sample_forces, 1.0), limit),
                         -config.loosen_speed * r.dt, close)
    elif not r.predicting and np.any(close > 0.0) and r.forces.max() >= config.max_force:
        if mode in (FingerMode.HOLD, FingerMode.RELEASE_WATCH):
            close, changes = _HELD, {**changes, "repush_remaining": 0.0}
        else:
            mode, close = FingerMode.EMERGENCY_STOP, _HELD
    return mode, close, changes


def _force_guard(r, mode, close, changes):
    """force_guard halt, let_go, on the mode the tick ends in (mode, close, changes): in a
    guarded mode, any F_k at or above max_force - force_limit_margin (predicted: or its
    one-sample prediction, on a still sample, where the rise is not the fingers' own
    closing) stops the closing and halts the arm (FORCE_HALT); an opening stays. let_go:
    lowering the object onto a support, the fingers open instead (the support has it)."""
    config = r.config
    if config.force_guard == "ignore" or mode not in GUARDED_MODES:
        return mode, close, changes
    limit = config.max_force - config.force_limit_margin
    forces = r.forces
    if r.predicting and r.still:
        forces = np.maximum(forces, rules.predicted_force(
            r.sample_forces, r.previous_sample_forces, 1.0))
    if not rules.guard_reached(forces, limit):
        return mode, close, changes
    changes = {**changes, "repush_remaining": 0.0}
    if config.force_guard == "let_go" and _lowering_onto_support(r, mode, changes):
        opened, distance = _LET_GO_OPENING[mode]
        return _opening(r, opened, getattr(config, distance), changes)
    return FingerMode.FORCE_HALT, np.minimum(close, 0.0), changes


# force_guard let_go: the mode the fingers open in, and the config field of how far.
_LET_GO_OPENING = {FingerMode.RELEASE_WATCH: (FingerMode.LOOSEN, "loosen_distance"),
                   FingerMode.PIVOT_HOLD: (FingerMode.REGRASP_OPEN, "regrasp_open_distance"),
                   FingerMode.TOO_HEAVY: (FingerMode.LET_GO, "loosen_distance"),
                   FingerMode.UNHOLDABLE: (FingerMode.LET_GO, "loosen_distance")}


def _lowering_onto_support(r, mode, changes):
    """Whether the arm lowers the held object onto a support in `mode`: a set-down, or
    the descent once the watch has settled (the stop at B jolts the grip in the air)."""
    if mode == FingerMode.RELEASE_WATCH:
        return (changes.get("watch_samples", r.state.watch_samples)
                >= r.config.release_settle_samples)
    return mode in _LET_GO_OPENING


def step(state, inputs, config, element_theta, element_phi, element_p_S=None):
    """One 25 ms tick: returns the next FingerControllerState. element_p_S (N, 3): the
    elements' positions on the dome (m; default from the angles and the dome radius).

    The mode's handler decides the transition and the closing; F2 filters the closing
    last, whatever the mode; the fingertip targets then move by it."""
    if element_p_S is None:
        element_p_S = element_positions_S(element_theta, element_phi)
    r = Readings(state, inputs, config, element_theta, element_phi, element_p_S)
    mode, close, changes = _force_guard(r, *_force_limit(r, *HANDLERS[state.mode](r)))
    half_gap = config.min_fingertip_separation / 2
    x = state.fingertip_x_FG + CLOSING_DIRECTION_FG * close
    x = np.array([max(x[0], half_gap), min(x[1], -half_gap)])
    new_sample = r.new_sample
    peak_force = max(changes.pop("peak_force", state.peak_force),
                     float(np.max(r.sample_forces)))
    return dc.replace(
        state, mode=mode, fingertip_x_FG=x, last_sample=inputs.sample, peak_force=peak_force,
        moved=bool(close[0] != 0.0 or close[1] != 0.0) or (state.moved and not new_sample),
        moved_before=state.moved if new_sample else state.moved_before,
        sample_forces=r.sample_forces, previous_sample_forces=r.previous_sample_forces,
        slip_AG=r.slip_AG, **changes)


class FingerController(PeriodicStep):
    """Both fingers' controller, updated every config.period s (seed 000: 25 ms).

    Args:
        element_theta, element_phi: (N,) the sensor's element polar and azimuth angles
            in S (rad), the same for both fingertips.
        config: FingerControllerConfig.
    Input ports (k = 1, 2):
        finger{k}_element_forces (3N): measured forces, row-major (N, 3), (F_x, F_y, F_z) N.
        finger{k}_displacements (2N): centroid displacement per sample, row-major (N, 2)
            along the element's x_E, y_E (m).
        sensor_sample (1): the sensor's sample index or sample time.
        stiffness_class (1), velocity_ratio (1): from StiffnessClassifier.
        arm_command (1): ArmCommand.
        R_AG_FG (9): orientation of FG in AG, row-major 3x3.
        finger_joint_angles (6): finger1_theta1..3, finger2_theta1..3 (rad).
        p_AG_FG (3): the arm trajectory's commanded FG origin in AG (m). Only the
            known_height release uses it: it is what a robot without touch knows of its
            hand (the arm planner's command, which the IK tracks), and reading it here
            keeps every release rule in this one state machine, the handshake unchanged.
    Output ports (latched from the FingerControllerState):
        fingertip_targets (2): target dome-centre x_FG of fingers 1, 2 (m).
        status (1): FingerStatus, to the arm.
        classify_request (1): 1 in CLASSIFY, to StiffnessClassifier's `grasping`.
        mode (1): FingerMode.
        slip_AG (6): each finger's selected element displacement in AG (m), for logs.
        grasp_offset_AG (3): how far the arm moves the grasp point (m): along z_AG (pivot
            regrasp), along x_AG (turning regrasp_higher).
        regrasps (1): re-grasps so far.
    """

    def __init__(self, element_theta, element_phi, config=None):
        self._config = config if config is not None else FingerControllerConfig()
        self._theta = np.asarray(element_theta, dtype=float)
        self._phi = np.asarray(element_phi, dtype=float)
        if self._theta.shape != self._phi.shape or self._theta.ndim != 1:
            raise ValueError("finger controller: element_theta and element_phi must be "
                             "1-D arrays of equal length")
        super().__init__(
            self._config.period, FingerControllerState.initial(self._config), outputs={
                "fingertip_targets": lambda s: s.fingertip_x_FG,
                "status": lambda s: [float(s.status)],
                "classify_request": lambda s: [float(s.classify_request)],
                "mode": lambda s: [float(s.mode)],
                "slip_AG": lambda s: s.slip_AG.ravel(),
                "grasp_offset_AG": lambda s: [s.grasp_offset_x_AG, 0.0, s.grasp_offset_z_AG],
                "regrasps": lambda s: [float(s.regrasps)]})
        n = self._theta.size
        self._n = n
        self._p_S = element_positions_S(self._theta, self._phi)
        self._force_ports = [self.DeclareVectorInputPort(
            name=f"finger{k}_element_forces", size=3 * n) for k in geo.FINGER_NAMES]
        self._displacement_ports = [self.DeclareVectorInputPort(
            name=f"finger{k}_displacements", size=2 * n) for k in geo.FINGER_NAMES]
        self._sample_port = self.DeclareVectorInputPort(name="sensor_sample", size=1)
        self._class_port = self.DeclareVectorInputPort(name="stiffness_class", size=1)
        self._ratio_port = self.DeclareVectorInputPort(name="velocity_ratio", size=1)
        self._command_port = self.DeclareVectorInputPort(name="arm_command", size=1)
        self._R_AG_FG_port = self.DeclareVectorInputPort(name="R_AG_FG", size=9)
        self._joint_port = self.DeclareVectorInputPort(name="finger_joint_angles", size=6)
        self._p_AG_FG_port = self.DeclareVectorInputPort(name="p_AG_FG", size=3)
        n = self._n
        self._readers = {  # FingerControllerInputs' fields: (ports, convert)
            "element_forces": (self._force_ports, lambda *f: np.array(f).reshape(2, n, 3)),
            "displacements": (self._displacement_ports,
                              lambda *d: np.array(d).reshape(2, n, 2)),
            "sample": ((self._sample_port,), lambda v: v[0]),
            "stiffness_class": ((self._class_port,), lambda v: int(round(v[0]))),
            "velocity_ratio": ((self._ratio_port,), lambda v: v[0]),
            "arm_command": ((self._command_port,),
                            lambda v: ArmCommand.from_port_value(v[0])),
            "R_AG_FG": ((self._R_AG_FG_port,), lambda v: v.reshape(3, 3)),
            "finger_joint_angles": ((self._joint_port,), lambda v: v.reshape(2, 3)),
            "p_AG_FG": ((self._p_AG_FG_port,), lambda v: v)}

    def next_state(self, context, state):
        # Read lazily: the arm's frame chain only for a finger slipping on a new sensor
        # sample, the hand's command only where a rule uses it; an idle tick is skipped
        # (periodic_step.py).
        return step(state, self.recorded_inputs(context, self._readers), self._config,
                    self._theta, self._phi, self._p_S)
