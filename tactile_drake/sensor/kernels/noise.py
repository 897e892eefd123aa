"""numpy's PCG64 seeded by SeedSequence (numpy.random.default_rng(entropy)), for the read
noise of a sample without building a Generator (~30 µs): integer arithmetic, the same
words on any machine (tests/test_sensor_kernels.py checks them against numpy's)."""

from llvmlite import ir
from numba import types
from numba.extending import intrinsic
import numpy as np

from tactile_drake.sensor.kernels import kernel

_M32 = np.uint64(0xFFFFFFFF)
_S16, _S32, _S58, _S63, _ONE = (np.uint64(16), np.uint64(32), np.uint64(58), np.uint64(63),
                                np.uint64(1))
_INIT_A, _MULT_A = np.uint64(0x43b0d7e5), np.uint64(0x931e8875)
_INIT_B, _MULT_B = np.uint64(0x8b51f9dd), np.uint64(0x58f38ded)
_MIX_L, _MIX_R = np.uint64(0xca01f9dd), np.uint64(0x4973f715)
_PCG_MULT_HI, _PCG_MULT_LO = np.uint64(0x2360ED051FC65DA4), np.uint64(0x4385DF649FCCF645)


@kernel
def _hashmix(value, hash_const):
    """SeedSequence's hashmix: (hashed value, next hash constant), uint32 in uint64."""
    value ^= hash_const
    hash_const = (hash_const * _MULT_A) & _M32
    value = (value * hash_const) & _M32
    return value ^ (value >> _S16), hash_const


@kernel
def _mix(x, y):
    result = (_MIX_L * x - _MIX_R * y) & _M32
    return result ^ (result >> _S16)


def _wide(builder, hi, lo):
    i128 = ir.IntType(128)
    return builder.or_(builder.shl(builder.zext(hi, i128), ir.Constant(i128, 64)),
                       builder.zext(lo, i128))


def _halves(context, builder, signature, value):
    i64 = ir.IntType(64)
    return context.make_tuple(builder, signature.return_type, [
        builder.trunc(builder.lshr(value, ir.Constant(value.type, 64)), i64),
        builder.trunc(value, i64)])


def _int128_op(name):
    """A uint64 (high, low) pair op of 128-bit integers, in LLVM's i128 (mod 2^128)."""
    def op(typingctx, a_hi, a_lo, b_hi, b_lo):
        def codegen(context, builder, signature, args):
            a, b = _wide(builder, *args[:2]), _wide(builder, *args[2:])
            return _halves(context, builder, signature, getattr(builder, name)(a, b))
        return types.UniTuple(types.uint64, 2)(types.uint64, types.uint64, types.uint64,
                                               types.uint64), codegen
    return intrinsic(op)


_mul128, _add128 = _int128_op("mul"), _int128_op("add")


@kernel
def _pcg64_step(state):
    """PCG64's LCG step of state [state_hi, state_lo, inc_hi, inc_lo], in place."""
    hi, lo = _mul128(state[0], state[1], _PCG_MULT_HI, _PCG_MULT_LO)
    state[0], state[1] = _add128(hi, lo, state[2], state[3])


@kernel
def pcg64_state(entropy):
    """[state_hi, state_lo, inc_hi, inc_lo] (uint64) of
    numpy.random.PCG64(numpy.random.SeedSequence(entropy)), entropy given as its uint32
    words (SeedSequence's pool of 4, mixed, then generate_state(4, uint64))."""
    pool = np.zeros(4, np.uint64)
    hash_const = _INIT_A
    for i in range(4):
        word = np.uint64(entropy[i]) if i < entropy.size else np.uint64(0)
        pool[i], hash_const = _hashmix(word, hash_const)
    for i_src in range(4):
        for i_dst in range(4):
            if i_src != i_dst:
                hashed, hash_const = _hashmix(pool[i_src], hash_const)
                pool[i_dst] = _mix(pool[i_dst], hashed)
    for i_src in range(4, entropy.size):
        for i_dst in range(4):
            hashed, hash_const = _hashmix(np.uint64(entropy[i_src]), hash_const)
            pool[i_dst] = _mix(pool[i_dst], hashed)
    words = np.empty(8, np.uint64)
    hash_const = _INIT_B
    for i in range(8):
        value = pool[i % 4] ^ hash_const
        hash_const = (hash_const * _MULT_B) & _M32
        value = (value * hash_const) & _M32
        words[i] = value ^ (value >> _S16)
    seed = np.empty(4, np.uint64)  # generate_state's uint64 view: low word first
    for i in range(4):
        seed[i] = words[2 * i] | (words[2 * i + 1] << _S32)
    # pcg_setseq_128_srandom_r: inc = (seq << 1) | 1; step; state += seed; step.
    state = np.zeros(4, np.uint64)
    state[2] = (seed[2] << _ONE) | (seed[3] >> _S63)
    state[3] = (seed[3] << _ONE) | _ONE
    _pcg64_step(state)
    state[0], state[1] = _add128(state[0], state[1], seed[0], seed[1])
    _pcg64_step(state)
    return state


@kernel
def _affine_after(A_hi, A_lo, G_hi, G_lo, B_hi, B_lo, H_hi, H_lo):
    """The LCG jump (A, G) followed by (B, H): x -> B (A x + G c) + H c."""
    A_hi, A_lo = _mul128(B_hi, B_lo, A_hi, A_lo)
    G_hi, G_lo = _mul128(B_hi, B_lo, G_hi, G_lo)
    G_hi, G_lo = _add128(G_hi, G_lo, H_hi, H_lo)
    return A_hi, A_lo, G_hi, G_lo


@kernel
def pcg64_jumps(n, stride):
    """(n, 4) uint64: row i is PCG64's jump by i * stride words, [A_hi, A_lo, G_hi,
    G_lo]: state -> A state + G inc (A = a^d, G = 1 + a + ... + a^(d-1), a the
    multiplier; numpy's advance computes the same map)."""
    zero, one = np.uint64(0), _ONE
    S_hi, S_lo, T_hi, T_lo = zero, one, zero, zero  # the jump by stride
    for _ in range(stride):
        S_hi, S_lo, T_hi, T_lo = _affine_after(S_hi, S_lo, T_hi, T_lo, _PCG_MULT_HI,
                                               _PCG_MULT_LO, zero, one)
    jumps = np.empty((n, 4), np.uint64)
    A_hi, A_lo, G_hi, G_lo = zero, one, zero, zero
    for i in range(n):
        jumps[i, 0], jumps[i, 1], jumps[i, 2], jumps[i, 3] = A_hi, A_lo, G_hi, G_lo
        A_hi, A_lo, G_hi, G_lo = _affine_after(A_hi, A_lo, G_hi, G_lo, S_hi, S_lo, T_hi,
                                               T_lo)
    return jumps


@kernel
def noise_words(entropy, runs, jumps_fine, jumps_coarse):
    """The 64-bit words w0..w1-1 of each run (w0, w1) of PCG64 seeded like
    numpy.random.default_rng(entropy) (its random_raw after advance(w0)), in an array
    from the runs' first word to their last (words outside the runs unset), and that
    first word. jumps_fine: pcg64_jumps(J, 1); jumps_coarse: pcg64_jumps(., J), as far
    as the last word. A run starts J-word jumps from the seeded state, not a walk."""
    seeded = pcg64_state(entropy)
    inc_hi, inc_lo = seeded[2], seeded[3]
    first, end = runs[0, 0], runs[0, 1]
    for r in range(1, runs.shape[0]):
        first, end = min(first, runs[r, 0]), max(end, runs[r, 1])
    words = np.empty(end - first, np.uint64)
    J = jumps_fine.shape[0]
    for r in range(runs.shape[0]):
        w = runs[r, 0]
        fine, coarse = jumps_fine[w % J], jumps_coarse[w // J]
        A_hi, A_lo, G_hi, G_lo = _affine_after(fine[0], fine[1], fine[2], fine[3],
                                               coarse[0], coarse[1], coarse[2], coarse[3])
        hi, lo = _mul128(A_hi, A_lo, seeded[0], seeded[1])
        G_hi, G_lo = _mul128(G_hi, G_lo, inc_hi, inc_lo)
        hi, lo = _add128(hi, lo, G_hi, G_lo)
        for w in range(runs[r, 0], runs[r, 1]):
            # The LCG step, then the XSL-RR output (random_raw).
            hi, lo = _mul128(hi, lo, _PCG_MULT_HI, _PCG_MULT_LO)
            hi, lo = _add128(hi, lo, inc_hi, inc_lo)
            value = hi ^ lo
            rot = hi >> _S58
            words[w - first] = (value >> rot) | (value << ((np.uint64(64) - rot) & _S63))
    return words, first
