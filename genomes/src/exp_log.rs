//! The natural logarithm and exponential of ARM's optimized-routines (Szabolcs Nagy, 2018; MIT
//! licence), the ones glibc (since 2.28) and musl ship, written out operation for operation as
//! glibc 2.36 runs them on a CPU with AVX2 and fused multiply-add: the same tables, the same
//! polynomials and every `a * b + c` that glibc's FMA build fuses fused here too (read off its
//! machine code), so the results are glibc's on such a machine bit for bit (tested on every
//! binade and millions of random arguments), on any machine, with or without FMA
//! (`f64::mul_add` is exact everywhere; without the instruction it is a software routine, much
//! slower, not different). Two exceptions: the exponential of arguments of magnitude 512 or
//! more, infinities and NaN are the platform's `exp` (glibc's special cases, never reached by
//! SBX, are not ported), and the logarithm's NaN for a negative argument is x86's default NaN.
//!
//! Why: bounded SBX takes two roots `x^(1/(eta+1)) = exp(ln x / (eta+1))` per crossed gene, a
//! quarter of a Rastrigin generation through the C library's two calls each. Here the common path
//! has no branch, so SBX runs it across lanes (the compiler vectorises part of the arithmetic;
//! the table look-ups stay scalar loads), and only the rare arguments (near 1 for the logarithm,
//! by our estimate about 6 % of SBX's; tiny or huge ones) take a scalar path, the same code glibc runs for them.
//! It also makes SBX's roots machine-independent: the C library picks its FMA or non-FMA build
//! by CPU, and the two differ in the last bit now and then.

/// `ln x` for each lane: `out[i] = ln(x[i])`, glibc's bits (see the module). `x` and `out` have
/// one length.
#[inline(always)]
pub(crate) fn ln_lanes(x: &[f64], out: &mut [f64]) {
    debug_assert_eq!(x.len(), out.len());
    by_chunks!(x, out, ln_main);
    for (o, &x) in out.iter_mut().zip(x) {
        if !ln_main_applies(x) {
            *o = ln_rare(x);
        }
    }
}

/// `exp x` for each lane: `out[i] = exp(x[i])`, glibc's bits (see the module). `x` and `out`
/// have one length.
#[inline(always)]
pub(crate) fn exp_lanes(x: &[f64], out: &mut [f64]) {
    debug_assert_eq!(x.len(), out.len());
    by_chunks!(x, out, exp_main);
    for (o, &x) in out.iter_mut().zip(x) {
        if !exp_main_applies(x) {
            *o = exp_rare(x);
        }
    }
}

/// Lanes per call of a main path: fixed-size arrays in and out, so that the compiler sees no
/// aliasing between them and can vectorise across the lanes.
const CHUNK: usize = 8;

/// `out[i] = f(x[i])`, [`CHUNK`] lanes at a time in fixed-size arrays and the remainder one by
/// one. A macro, not a function taking `f`: a function pointer or closure was not inlined into
/// the callers' AVX2 + FMA build.
macro_rules! by_chunks {
    ($x:expr, $out:expr, $f:ident) => {{
        let (x, out): (&[f64], &mut [f64]) = ($x, $out);
        let mut xs = x.chunks_exact(CHUNK);
        let mut os = out.chunks_exact_mut(CHUNK);
        for (xc, oc) in (&mut xs).zip(&mut os) {
            let xc: &[f64; CHUNK] = xc.try_into().expect("chunks_exact");
            let oc: &mut [f64; CHUNK] = oc.try_into().expect("chunks_exact");
            let mut o = [0.0; CHUNK];
            for i in 0..CHUNK {
                o[i] = $f(xc[i]);
            }
            *oc = o;
        }
        for (o, &x) in os.into_remainder().iter_mut().zip(xs.remainder()) {
            *o = $f(x);
        }
    }};
}
use by_chunks;

/// `ln x`, glibc's bits (see the module).
#[inline(always)]
pub(crate) fn ln(x: f64) -> f64 {
    if ln_main_applies(x) {
        ln_main(x)
    } else {
        ln_rare(x)
    }
}

/// `exp x`, glibc's bits (see the module).
#[inline(always)]
pub(crate) fn exp(x: f64) -> f64 {
    if exp_main_applies(x) {
        exp_main(x)
    } else {
        exp_rare(x)
    }
}

const ONE: u64 = 0x3ff0_0000_0000_0000;
/// 1 - 2^-4 and 1 + 0x1.09p-4 (as bits): the logarithm's near-1 interval `[LO, HI)`.
const LN_NEAR_LO: u64 = 0x3fee_0000_0000_0000;
const LN_NEAR_HI: u64 = 0x3ff1_0900_0000_0000;
/// The table's subintervals are offset by this (0x1.6p-1 as bits).
const LN_OFF: u64 = 0x3fe6_0000_0000_0000;
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fefa_3800);
const LN2_LO: f64 = f64::from_bits(0x3d2e_f357_93c7_6730);
/// log1p(r) - r for the main path: A[0..5].
const LN_A: [f64; 5] = [
    f64::from_bits(0xbfe0_0000_0000_0001),
    f64::from_bits(0x3fd5_5555_5551_305b),
    f64::from_bits(0xbfcf_ffff_ffeb_4590),
    f64::from_bits(0x3fc9_99b3_24f1_0111),
    f64::from_bits(0xbfc5_5575_e506_c89f),
];
/// log1p(r) near 1: B[0..11].
const LN_B: [f64; 11] = [
    f64::from_bits(0xbfe0_0000_0000_0000),
    f64::from_bits(0x3fd5_5555_5555_5577),
    f64::from_bits(0xbfcf_ffff_ffff_fdcb),
    f64::from_bits(0x3fc9_9999_9995_dd0c),
    f64::from_bits(0xbfc5_5555_5567_45a7),
    f64::from_bits(0x3fc2_4924_a344_de30),
    f64::from_bits(0xbfbf_ffff_a442_3d65),
    f64::from_bits(0x3fbc_7184_282a_d6ca),
    f64::from_bits(0xbfb9_99eb_43b0_68ff),
    f64::from_bits(0x3fb7_8182_f7af_d085),
    f64::from_bits(0xbfb5_5213_75d1_45cd),
];

/// Whether `x` takes the logarithm's main (table) path: positive, normal, finite, and not
/// within `[1 - 2^-4, 1 + 0x1.09p-4)`.
#[inline(always)]
fn ln_main_applies(x: f64) -> bool {
    let ix = x.to_bits();
    let top = ix >> 48;
    ix.wrapping_sub(LN_NEAR_LO) >= LN_NEAR_HI - LN_NEAR_LO
        && top.wrapping_sub(0x0010) < 0x7ff0 - 0x0010
}

/// The main path of the logarithm, for any `x` (a meaningless value when `x` does not take it,
/// but no panic: the table index is masked), so that lanes run it without a branch.
#[inline(always)]
fn ln_main(x: f64) -> f64 {
    ln_reduced(x.to_bits())
}

/// The main path for the bits `ix` of a positive normal number.
#[inline(always)]
fn ln_reduced(ix: u64) -> f64 {
    let tmp = ix.wrapping_sub(LN_OFF);
    let i = ((tmp >> 45) & 127) as usize;
    // k = tmp >> 52 (arithmetic), exactly as a double, without a 64-bit arithmetic shift (AVX2
    // has none): the 12 bits with their sign bit flipped, placed in 1.5 * 2^52's mantissa, less
    // 1.5 * 2^52 + 2^11 (all integers below 2^53, so exact).
    let k = (tmp >> 52) ^ 0x800;
    let kd = f64::from_bits(0x4338_0000_0000_0000 | k) - (6_755_399_441_055_744.0 + 2048.0);
    let iz = ix.wrapping_sub(tmp & (0xfff << 52));
    let invc = f64::from_bits(LOG_TAB[2 * i]);
    let logc = f64::from_bits(LOG_TAB[2 * i + 1]);
    let z = f64::from_bits(iz);
    let r = z.mul_add(invc, -1.0);
    let w = kd.mul_add(LN2_HI, logc);
    let hi = r + w;
    let lo = kd.mul_add(LN2_LO, (w - hi) + r);
    let r2 = r * r;
    let a12 = r.mul_add(LN_A[2], LN_A[1]);
    let r3 = r * r2;
    let a34 = r.mul_add(LN_A[4], LN_A[3]);
    let lo = r2.mul_add(LN_A[0], lo);
    let p = a34.mul_add(r2, a12);
    r3.mul_add(p, lo) + hi
}

/// The logarithm where the main path does not apply: near 1, subnormal, zero, negative, infinite
/// or NaN (glibc's paths for them). Inlined, so that its fused multiply-adds are the caller's
/// instructions (a separate function compiled for the baseline would call a software `fma`).
#[inline(always)]
fn ln_rare(x: f64) -> f64 {
    let ix = x.to_bits();
    if ix.wrapping_sub(LN_NEAR_LO) < LN_NEAR_HI - LN_NEAR_LO {
        if ix == ONE {
            return 0.0;
        }
        let b = &LN_B;
        let r = x - 1.0;
        let r2 = r * r;
        let p1 = r2.mul_add(b[3], r.mul_add(b[2], b[1]));
        let p2 = r2.mul_add(b[6], r.mul_add(b[5], b[4]));
        let r3 = r * r2;
        let p3 = r3.mul_add(b[10], r2.mul_add(b[9], r.mul_add(b[8], b[7])));
        let p = p3.mul_add(r3, p2).mul_add(r3, p1);
        // r split into a high part of 26 bits and the rest.
        let s = r.mul_add(TWO_27, r);
        let rhi = (-TWO_27).mul_add(r, s);
        let rlo = r - rhi;
        let rhi2 = rhi * rhi;
        let hi = rhi2.mul_add(b[0], r);
        let lo = rhi2.mul_add(b[0], r - hi);
        let lo = (b[0] * rlo).mul_add(r + rhi, lo);
        return hi + p.mul_add(r3, lo);
    }
    let top = ix >> 48;
    if ix << 1 == 0 {
        return f64::NEG_INFINITY;
    }
    if ix == f64::INFINITY.to_bits() {
        return x;
    }
    if top & 0x8000 != 0 || top & 0x7ff0 == 0x7ff0 {
        // glibc's invalid result, (x - x) / (x - x): the argument if it is a NaN (quietened),
        // else x86's default NaN.
        return if x.is_nan() {
            x + x
        } else {
            f64::from_bits(0xfff8_0000_0000_0000)
        };
    }
    // Subnormal: normalise (exactly) and take the main path.
    ln_reduced((x * TWO_52).to_bits().wrapping_sub(52 << 52))
}

const TWO_27: f64 = 134_217_728.0;
const TWO_52: f64 = 4_503_599_627_370_496.0;

const EXP_INV_LN2_N: f64 = f64::from_bits(0x4067_1547_652b_82fe);
const EXP_NEG_LN2_HI_N: f64 = f64::from_bits(0xbf76_2e42_fefa_0000);
const EXP_NEG_LN2_LO_N: f64 = f64::from_bits(0xbd0c_f79a_bc9e_3b3a);
const EXP_SHIFT: f64 = f64::from_bits(0x4338_0000_0000_0000);
/// exp(r) - 1 - r: C2..C5.
const EXP_C: [f64; 4] = [
    f64::from_bits(0x3fdf_ffff_ffff_fdbd),
    f64::from_bits(0x3fc5_5555_5555_543c),
    f64::from_bits(0x3fa5_5555_cf17_2b91),
    f64::from_bits(0x3f81_1111_67a4_d017),
];

/// Whether `x` takes the exponential's main path: `2^-54 <= |x| < 512` (NaN and the
/// infinities are outside).
#[inline(always)]
fn exp_main_applies(x: f64) -> bool {
    let abstop = (x.to_bits() >> 52) & 0x7ff;
    abstop.wrapping_sub(0x3c9) < 0x408 - 0x3c9
}

/// The main path of the exponential, for any `x` (meaningless where it does not apply, but no
/// panic), so that lanes run it without a branch.
#[inline(always)]
fn exp_main(x: f64) -> f64 {
    let z = x.mul_add(EXP_INV_LN2_N, EXP_SHIFT);
    let ki = z.to_bits();
    let kd = z - EXP_SHIFT;
    let r = kd.mul_add(EXP_NEG_LN2_LO_N, kd.mul_add(EXP_NEG_LN2_HI_N, x));
    let idx = 2 * (ki & 127) as usize;
    let top = ki << 45;
    let c23 = r.mul_add(EXP_C[1], EXP_C[0]);
    let tail = f64::from_bits(EXP_TAB[idx]);
    let t = r + tail;
    let sbits = EXP_TAB[idx + 1].wrapping_add(top);
    let r2 = r * r;
    let c45 = r.mul_add(EXP_C[3], EXP_C[2]);
    let t = c23.mul_add(r2, t);
    let r4 = r2 * r2;
    let tmp = r4.mul_add(c45, t);
    let scale = f64::from_bits(sbits);
    scale.mul_add(tmp, scale)
}

/// The exponential where the main path does not apply: `1 + x` for `|x| < 2^-54` (glibc's
/// value), else the platform's `exp` (512 or more in magnitude, infinities and NaN: never an
/// argument of SBX's roots, whose exponents `ln x / (eta + 1)` lie within +-37 / (eta + 1), or
/// are -infinity for a zero draw, whose exponential is 0 on any platform).
#[inline(always)]
fn exp_rare(x: f64) -> f64 {
    let abstop = (x.to_bits() >> 52) & 0x7ff;
    if abstop < 0x3c9 { 1.0 + x } else { x.exp() }
}

/// `2^(k/128)` for k = 0..128 as (tail, bits - (k << 45)) pairs: `EXP_TAB[2k]` the low part of
/// the value, `EXP_TAB[2k + 1]` its bits less `k << 45` (so adding `ki << 45` makes the scale).
#[rustfmt::skip]
static EXP_TAB: [u64; 256] = [
    0x0000000000000000, 0x3ff0000000000000, 0x3c9b3b4f1a88bf6e, 0x3feff63da9fb3335,
    0xbc7160139cd8dc5d, 0x3fefec9a3e778061, 0xbc905e7a108766d1, 0x3fefe315e86e7f85,
    0x3c8cd2523567f613, 0x3fefd9b0d3158574, 0xbc8bce8023f98efa, 0x3fefd06b29ddf6de,
    0x3c60f74e61e6c861, 0x3fefc74518759bc8, 0x3c90a3e45b33d399, 0x3fefbe3ecac6f383,
    0x3c979aa65d837b6d, 0x3fefb5586cf9890f, 0x3c8eb51a92fdeffc, 0x3fefac922b7247f7,
    0x3c3ebe3d702f9cd1, 0x3fefa3ec32d3d1a2, 0xbc6a033489906e0b, 0x3fef9b66affed31b,
    0xbc9556522a2fbd0e, 0x3fef9301d0125b51, 0xbc5080ef8c4eea55, 0x3fef8abdc06c31cc,
    0xbc91c923b9d5f416, 0x3fef829aaea92de0, 0x3c80d3e3e95c55af, 0x3fef7a98c8a58e51,
    0xbc801b15eaa59348, 0x3fef72b83c7d517b, 0xbc8f1ff055de323d, 0x3fef6af9388c8dea,
    0x3c8b898c3f1353bf, 0x3fef635beb6fcb75, 0xbc96d99c7611eb26, 0x3fef5be084045cd4,
    0x3c9aecf73e3a2f60, 0x3fef54873168b9aa, 0xbc8fe782cb86389d, 0x3fef4d5022fcd91d,
    0x3c8a6f4144a6c38d, 0x3fef463b88628cd6, 0x3c807a05b0e4047d, 0x3fef3f49917ddc96,
    0x3c968efde3a8a894, 0x3fef387a6e756238, 0x3c875e18f274487d, 0x3fef31ce4fb2a63f,
    0x3c80472b981fe7f2, 0x3fef2b4565e27cdd, 0xbc96b87b3f71085e, 0x3fef24dfe1f56381,
    0x3c82f7e16d09ab31, 0x3fef1e9df51fdee1, 0xbc3d219b1a6fbffa, 0x3fef187fd0dad990,
    0x3c8b3782720c0ab4, 0x3fef1285a6e4030b, 0x3c6e149289cecb8f, 0x3fef0cafa93e2f56,
    0x3c834d754db0abb6, 0x3fef06fe0a31b715, 0x3c864201e2ac744c, 0x3fef0170fc4cd831,
    0x3c8fdd395dd3f84a, 0x3feefc08b26416ff, 0xbc86a3803b8e5b04, 0x3feef6c55f929ff1,
    0xbc924aedcc4b5068, 0x3feef1a7373aa9cb, 0xbc9907f81b512d8e, 0x3feeecae6d05d866,
    0xbc71d1e83e9436d2, 0x3feee7db34e59ff7, 0xbc991919b3ce1b15, 0x3feee32dc313a8e5,
    0x3c859f48a72a4c6d, 0x3feedea64c123422, 0xbc9312607a28698a, 0x3feeda4504ac801c,
    0xbc58a78f4817895b, 0x3feed60a21f72e2a, 0xbc7c2c9b67499a1b, 0x3feed1f5d950a897,
    0x3c4363ed60c2ac11, 0x3feece086061892d, 0x3c9666093b0664ef, 0x3feeca41ed1d0057,
    0x3c6ecce1daa10379, 0x3feec6a2b5c13cd0, 0x3c93ff8e3f0f1230, 0x3feec32af0d7d3de,
    0x3c7690cebb7aafb0, 0x3feebfdad5362a27, 0x3c931dbdeb54e077, 0x3feebcb299fddd0d,
    0xbc8f94340071a38e, 0x3feeb9b2769d2ca7, 0xbc87deccdc93a349, 0x3feeb6daa2cf6642,
    0xbc78dec6bd0f385f, 0x3feeb42b569d4f82, 0xbc861246ec7b5cf6, 0x3feeb1a4ca5d920f,
    0x3c93350518fdd78e, 0x3feeaf4736b527da, 0x3c7b98b72f8a9b05, 0x3feead12d497c7fd,
    0x3c9063e1e21c5409, 0x3feeab07dd485429, 0x3c34c7855019c6ea, 0x3feea9268a5946b7,
    0x3c9432e62b64c035, 0x3feea76f15ad2148, 0xbc8ce44a6199769f, 0x3feea5e1b976dc09,
    0xbc8c33c53bef4da8, 0x3feea47eb03a5585, 0xbc845378892be9ae, 0x3feea34634ccc320,
    0xbc93cedd78565858, 0x3feea23882552225, 0x3c5710aa807e1964, 0x3feea155d44ca973,
    0xbc93b3efbf5e2228, 0x3feea09e667f3bcd, 0xbc6a12ad8734b982, 0x3feea012750bdabf,
    0xbc6367efb86da9ee, 0x3fee9fb23c651a2f, 0xbc80dc3d54e08851, 0x3fee9f7df9519484,
    0xbc781f647e5a3ecf, 0x3fee9f75e8ec5f74, 0xbc86ee4ac08b7db0, 0x3fee9f9a48a58174,
    0xbc8619321e55e68a, 0x3fee9feb564267c9, 0x3c909ccb5e09d4d3, 0x3feea0694fde5d3f,
    0xbc7b32dcb94da51d, 0x3feea11473eb0187, 0x3c94ecfd5467c06b, 0x3feea1ed0130c132,
    0x3c65ebe1abd66c55, 0x3feea2f336cf4e62, 0xbc88a1c52fb3cf42, 0x3feea427543e1a12,
    0xbc9369b6f13b3734, 0x3feea589994cce13, 0xbc805e843a19ff1e, 0x3feea71a4623c7ad,
    0xbc94d450d872576e, 0x3feea8d99b4492ed, 0x3c90ad675b0e8a00, 0x3feeaac7d98a6699,
    0x3c8db72fc1f0eab4, 0x3feeace5422aa0db, 0xbc65b6609cc5e7ff, 0x3feeaf3216b5448c,
    0x3c7bf68359f35f44, 0x3feeb1ae99157736, 0xbc93091fa71e3d83, 0x3feeb45b0b91ffc6,
    0xbc5da9b88b6c1e29, 0x3feeb737b0cdc5e5, 0xbc6c23f97c90b959, 0x3feeba44cbc8520f,
    0xbc92434322f4f9aa, 0x3feebd829fde4e50, 0xbc85ca6cd7668e4b, 0x3feec0f170ca07ba,
    0x3c71affc2b91ce27, 0x3feec49182a3f090, 0x3c6dd235e10a73bb, 0x3feec86319e32323,
    0xbc87c50422622263, 0x3feecc667b5de565, 0x3c8b1c86e3e231d5, 0x3feed09bec4a2d33,
    0xbc91bbd1d3bcbb15, 0x3feed503b23e255d, 0x3c90cc319cee31d2, 0x3feed99e1330b358,
    0x3c8469846e735ab3, 0x3feede6b5579fdbf, 0xbc82dfcd978e9db4, 0x3feee36bbfd3f37a,
    0x3c8c1a7792cb3387, 0x3feee89f995ad3ad, 0xbc907b8f4ad1d9fa, 0x3feeee07298db666,
    0xbc55c3d956dcaeba, 0x3feef3a2b84f15fb, 0xbc90a40e3da6f640, 0x3feef9728de5593a,
    0xbc68d6f438ad9334, 0x3feeff76f2fb5e47, 0xbc91eee26b588a35, 0x3fef05b030a1064a,
    0x3c74ffd70a5fddcd, 0x3fef0c1e904bc1d2, 0xbc91bdfbfa9298ac, 0x3fef12c25bd71e09,
    0x3c736eae30af0cb3, 0x3fef199bdd85529c, 0x3c8ee3325c9ffd94, 0x3fef20ab5fffd07a,
    0x3c84e08fd10959ac, 0x3fef27f12e57d14b, 0x3c63cdaf384e1a67, 0x3fef2f6d9406e7b5,
    0x3c676b2c6c921968, 0x3fef3720dcef9069, 0xbc808a1883ccb5d2, 0x3fef3f0b555dc3fa,
    0xbc8fad5d3ffffa6f, 0x3fef472d4a07897c, 0xbc900dae3875a949, 0x3fef4f87080d89f2,
    0x3c74a385a63d07a7, 0x3fef5818dcfba487, 0xbc82919e2040220f, 0x3fef60e316c98398,
    0x3c8e5a50d5c192ac, 0x3fef69e603db3285, 0x3c843a59ac016b4b, 0x3fef7321f301b460,
    0xbc82d52107b43e1f, 0x3fef7c97337b9b5f, 0xbc892ab93b470dc9, 0x3fef864614f5a129,
    0x3c74b604603a88d3, 0x3fef902ee78b3ff6, 0x3c83c5ec519d7271, 0x3fef9a51fbc74c83,
    0xbc8ff7128fd391f0, 0x3fefa4afa2a490da, 0xbc8dae98e223747d, 0x3fefaf482d8e67f1,
    0x3c8ec3bc41aa2008, 0x3fefba1bee615a27, 0x3c842b94c3a9eb32, 0x3fefc52b376bba97,
    0x3c8a64a931d185ee, 0x3fefd0765b6e4540, 0xbc8e37bae43be3ed, 0x3fefdbfdad9cbe14,
    0x3c77893b4d91cd9d, 0x3fefe7c1819e90d8, 0x3c5305c14160cc89, 0x3feff3c22b8f71f1,
];

/// `(1/c, log c)` for the 128 subintervals of `[0x1.6p-1, 0x1.6p0)` (as bits): `LOG_TAB[2i]` is
/// `1/c`, `LOG_TAB[2i + 1]` is `log c`.
#[rustfmt::skip]
static LOG_TAB: [u64; 256] = [
    0x3ff734f0c3e0de9f, 0xbfd7cc7f79e69000, 0x3ff713786a2ce91f, 0xbfd76feec20d0000,
    0x3ff6f26008fab5a0, 0xbfd713e31351e000, 0x3ff6d1a61f138c7d, 0xbfd6b85b38287800,
    0x3ff6b1490bc5b4d1, 0xbfd65d5590807800, 0x3ff69147332f0cba, 0xbfd602d076180000,
    0x3ff6719f18224223, 0xbfd5a8ca86909000, 0x3ff6524f99a51ed9, 0xbfd54f4356035000,
    0x3ff63356aa8f24c4, 0xbfd4f637c36b4000, 0x3ff614b36b9ddc14, 0xbfd49da7fda85000,
    0x3ff5f66452c65c4c, 0xbfd445923989a800, 0x3ff5d867b5912c4f, 0xbfd3edf439b0b800,
    0x3ff5babccb5b90de, 0xbfd396ce448f7000, 0x3ff59d61f2d91a78, 0xbfd3401e17bda000,
    0x3ff5805612465687, 0xbfd2e9e2ef468000, 0x3ff56397cee76bd3, 0xbfd2941b3830e000,
    0x3ff54725e2a77f93, 0xbfd23ec58cda8800, 0x3ff52aff42064583, 0xbfd1e9e129279000,
    0x3ff50f22dbb2bddf, 0xbfd1956d2b48f800, 0x3ff4f38f4734ded7, 0xbfd141679ab9f800,
    0x3ff4d843cfde2840, 0xbfd0edd094ef9800, 0x3ff4bd3ec078a3c8, 0xbfd09aa518db1000,
    0x3ff4a27fc3e0258a, 0xbfd047e65263b800, 0x3ff4880524d48434, 0xbfcfeb224586f000,
    0x3ff46dce1b192d0b, 0xbfcf474a7517b000, 0x3ff453d9d3391854, 0xbfcea4443d103000,
    0x3ff43a2744b4845a, 0xbfce020d44e9b000, 0x3ff420b54115f8fb, 0xbfcd60a22977f000,
    0x3ff40782da3ef4b1, 0xbfccc00104959000, 0x3ff3ee8f5d57fe8f, 0xbfcc202956891000,
    0x3ff3d5d9a00b4ce9, 0xbfcb81178d811000, 0x3ff3bd60c010c12b, 0xbfcae2c9ccd3d000,
    0x3ff3a5242b75dab8, 0xbfca45402e129000, 0x3ff38d22cd9fd002, 0xbfc9a877681df000,
    0x3ff3755bc5847a1c, 0xbfc90c6d69483000, 0x3ff35dce49ad36e2, 0xbfc87120a645c000,
    0x3ff34679984dd440, 0xbfc7d68fb4143000, 0x3ff32f5cceffcb24, 0xbfc73cb83c627000,
    0x3ff3187775a10d49, 0xbfc6a39a9b376000, 0x3ff301c8373e3990, 0xbfc60b3154b7a000,
    0x3ff2eb4ebb95f841, 0xbfc5737d76243000, 0x3ff2d50a0219a9d1, 0xbfc4dc7b8fc23000,
    0x3ff2bef9a8b7fd2a, 0xbfc4462c51d20000, 0x3ff2a91c7a0c1bab, 0xbfc3b08abc830000,
    0x3ff293726014b530, 0xbfc31b996b490000, 0x3ff27dfa5757a1f5, 0xbfc2875490a44000,
    0x3ff268b39b1d3bbf, 0xbfc1f3b9f879a000, 0x3ff2539d838ff5bd, 0xbfc160c8252ca000,
    0x3ff23eb7aac9083b, 0xbfc0ce7f57f72000, 0x3ff22a012ba940b6, 0xbfc03cdc49fea000,
    0x3ff2157996cc4132, 0xbfbf57bdbc4b8000, 0x3ff201201dd2fc9b, 0xbfbe370896404000,
    0x3ff1ecf4494d480b, 0xbfbd17983ef94000, 0x3ff1d8f5528f6569, 0xbfbbf9674ed8a000,
    0x3ff1c52311577e7c, 0xbfbadc79202f6000, 0x3ff1b17c74cb26e9, 0xbfb9c0c3e7288000,
    0x3ff19e010c2c1ab6, 0xbfb8a646b372c000, 0x3ff18ab07bb670bd, 0xbfb78d01b3ac0000,
    0x3ff1778a25efbcb6, 0xbfb674f145380000, 0x3ff1648d354c31da, 0xbfb55e0e6d878000,
    0x3ff151b990275fdd, 0xbfb4485cdea1e000, 0x3ff13f0ea432d24c, 0xbfb333d94d6aa000,
    0x3ff12c8b7210f9da, 0xbfb22079f8c56000, 0x3ff11a3028ecb531, 0xbfb10e4698622000,
    0x3ff107fbda8434af, 0xbfaffa6c6ad20000, 0x3ff0f5ee0f4e6bb3, 0xbfadda8d4a774000,
    0x3ff0e4065d2a9fce, 0xbfabbcece4850000, 0x3ff0d244632ca521, 0xbfa9a1894012c000,
    0x3ff0c0a77ce2981a, 0xbfa788583302c000, 0x3ff0af2f83c636d1, 0xbfa5715e67d68000,
    0x3ff09ddb98a01339, 0xbfa35c8a49658000, 0x3ff08cabaf52e7df, 0xbfa149e364154000,
    0x3ff07b9f2f4e28fb, 0xbf9e72c082eb8000, 0x3ff06ab58c358f19, 0xbf9a55f152528000,
    0x3ff059eea5ecf92c, 0xbf963d62cf818000, 0x3ff04949cdd12c90, 0xbf9228fb8caa0000,
    0x3ff038c6c6f0ada9, 0xbf8c317b20f90000, 0x3ff02865137932a9, 0xbf8419355daa0000,
    0x3ff0182427ea7348, 0xbf781203c2ec0000, 0x3ff008040614b195, 0xbf60040979240000,
    0x3fefe01ff726fa1a, 0x3f6feff384900000, 0x3fefa11cc261ea74, 0x3f87dc41353d0000,
    0x3fef6310b081992e, 0x3f93cea3c4c28000, 0x3fef25f63ceeadcd, 0x3f9b9fc114890000,
    0x3feee9c8039113e7, 0x3fa1b0d8ce110000, 0x3feeae8078cbb1ab, 0x3fa58a5bd001c000,
    0x3fee741aa29d0c9b, 0x3fa95c8340d88000, 0x3fee3a91830a99b5, 0x3fad276aef578000,
    0x3fee01e009609a56, 0x3fb07598e598c000, 0x3fedca01e577bb98, 0x3fb253f5e30d2000,
    0x3fed92f20b7c9103, 0x3fb42edd8b380000, 0x3fed5cac66fb5cce, 0x3fb606598757c000,
    0x3fed272caa5ede9d, 0x3fb7da76356a0000, 0x3fecf26e3e6b2ccd, 0x3fb9ab434e1c6000,
    0x3fecbe6da2a77902, 0x3fbb78c7bb0d6000, 0x3fec8b266d37086d, 0x3fbd431332e72000,
    0x3fec5894bd5d5804, 0x3fbf0a3171de6000, 0x3fec26b533bb9f8c, 0x3fc067152b914000,
    0x3febf583eeece73f, 0x3fc147858292b000, 0x3febc4fd75db96c1, 0x3fc2266ecdca3000,
    0x3feb951e0c864a28, 0x3fc303d7a6c55000, 0x3feb65e2c5ef3e2c, 0x3fc3dfc33c331000,
    0x3feb374867c9888b, 0x3fc4ba366b7a8000, 0x3feb094b211d304a, 0x3fc5933928d1f000,
    0x3feadbe885f2ef7e, 0x3fc66acd2418f000, 0x3feaaf1d31603da2, 0x3fc740f8ec669000,
    0x3fea82e63fd358a7, 0x3fc815c0f51af000, 0x3fea5740ef09738b, 0x3fc8e92954f68000,
    0x3fea2c2a90ab4b27, 0x3fc9bb3602f84000, 0x3fea01a01393f2d1, 0x3fca8bed1c2c0000,
    0x3fe9d79f24db3c1b, 0x3fcb5b515c01d000, 0x3fe9ae2505c7b190, 0x3fcc2967ccbcc000,
    0x3fe9852ef297ce2f, 0x3fccf635d5486000, 0x3fe95cbaeea44b75, 0x3fcdc1bd3446c000,
    0x3fe934c69de74838, 0x3fce8c01b8cfe000, 0x3fe90d4f2f6752e6, 0x3fcf5509c0179000,
    0x3fe8e6528effd79d, 0x3fd00e6c121fb800, 0x3fe8bfce9fcc007c, 0x3fd071b80e93d000,
    0x3fe899c0dabec30e, 0x3fd0d46b9e867000, 0x3fe87427aa2317fb, 0x3fd13687334bd000,
    0x3fe84f00acb39a08, 0x3fd1980d67234800, 0x3fe82a49e8653e55, 0x3fd1f8ffe0cc8000,
    0x3fe8060195f40260, 0x3fd2595fd7636800, 0x3fe7e22563e0a329, 0x3fd2b9300914a800,
    0x3fe7beb377dcb5ad, 0x3fd3187210436000, 0x3fe79baa679725c2, 0x3fd377266dec1800,
    0x3fe77907f2170657, 0x3fd3d54ffbaf3000, 0x3fe756cadbd6130c, 0x3fd432eee32fe000,
];

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// Arguments that exercise every path: each binade's edges, the near-1 interval's edges,
    /// the table's subinterval edges, subnormals, specials, and random bits.
    fn ln_arguments() -> Vec<f64> {
        let mut xs = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        xs.extend([f64::MIN_POSITIVE, f64::MAX, 5e-324, 1e-310, 2.2e-308]);
        for e in -1074..=1023 {
            let x = 2f64.powi(e);
            xs.extend([
                x,
                f64::from_bits(x.to_bits().wrapping_add(1)),
                f64::from_bits(x.to_bits().wrapping_sub(1)),
            ]);
        }
        for edge in [LN_NEAR_LO, LN_NEAR_HI, ONE] {
            for d in 0..64u64 {
                xs.extend([
                    f64::from_bits(edge.wrapping_add(d)),
                    f64::from_bits(edge.wrapping_sub(d)),
                ]);
            }
        }
        for i in 0..=256u64 {
            let b = LN_OFF + (i << 45);
            xs.extend([
                f64::from_bits(b),
                f64::from_bits(b.wrapping_sub(1)),
                f64::from_bits(b.wrapping_add(1)),
            ]);
        }
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2018);
        for _ in 0..400_000 {
            // Random bits (all binades), SBX's range (0, 2^52], and near 1.
            xs.push(f64::from_bits(rng.random::<u64>() >> 1));
            xs.push(rng.random::<f64>() * 2.0);
            xs.push(1.0 / (2.0 - 2.0 * rng.random::<f64>()));
            xs.push(1.0 + (rng.random::<f64>() - 0.5) / 4.0);
        }
        xs
    }

    fn exp_arguments() -> Vec<f64> {
        let mut xs = vec![
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e-300,
        ];
        xs.extend([
            709.7,
            -708.0,
            -745.2,
            512.0,
            -512.0,
            511.9,
            2f64.powi(-54),
            2f64.powi(-55),
        ]);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2019);
        for _ in 0..400_000 {
            xs.push(f64::from_bits(rng.random::<u64>()));
            xs.push((rng.random::<f64>() - 0.5) * 6.0);
            xs.push((rng.random::<f64>() - 0.5) * 1400.0);
            xs.push((rng.random::<f64>() - 0.5) * 1e-10);
        }
        // Every multiple of ln 2 / 128 in the SBX range, and its neighbours.
        for k in -600..=600 {
            let x = f64::from(k) * std::f64::consts::LN_2 / 128.0;
            xs.extend([
                x,
                f64::from_bits(x.to_bits().wrapping_add(1)),
                f64::from_bits(x.to_bits().wrapping_sub(1)),
            ]);
        }
        xs
    }

    /// Whether the C library here is glibc's optimized-routines build with FMA (glibc 2.28 or
    /// later picks it on a CPU with FMA and AVX2), the one the port reproduces; elsewhere the
    /// comparison is to within one ulp. (An x86-64 glibc older than 2.28 would fail the exact
    /// comparison: its logarithm is another algorithm.)
    fn libm_is_the_reference() -> bool {
        #[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
        {
            std::is_x86_feature_detected!("fma") && std::is_x86_feature_detected!("avx2")
        }
        #[cfg(not(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu")))]
        {
            false
        }
    }

    fn ulps(a: f64, b: f64) -> u64 {
        if a.is_nan() && b.is_nan() || a == b {
            return 0;
        }
        (a.to_bits() as i64)
            .wrapping_sub(b.to_bits() as i64)
            .unsigned_abs()
    }

    fn check(name: &str, xs: &[f64], ours: impl Fn(f64) -> f64, libm: impl Fn(f64) -> f64) {
        let exact = libm_is_the_reference();
        let mut worst = 0;
        for &x in xs {
            let (a, b) = (ours(x), libm(x));
            if a.is_nan() || b.is_nan() {
                assert!(
                    a.is_nan() && b.is_nan(),
                    "{name}({x:e}) = {a:e}, C library {b:e}"
                );
                continue;
            }
            if exact {
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "{name}({x:e} = {:#x}) = {a:e}, glibc {b:e}",
                    x.to_bits()
                );
            }
            worst = worst.max(ulps(a, b));
        }
        assert!(worst <= 1, "{name}: {worst} ulps from the C library");
    }

    #[test]
    fn ln_is_glibcs() {
        check("ln", &ln_arguments(), ln, f64::ln);
    }

    #[test]
    fn exp_is_glibcs() {
        check("exp", &exp_arguments(), exp, f64::exp);
    }

    #[test]
    fn lanes_are_the_scalar_functions() {
        for (xs, f, lanes) in [
            (
                ln_arguments(),
                ln as fn(f64) -> f64,
                ln_lanes as fn(&[f64], &mut [f64]),
            ),
            (exp_arguments(), exp, exp_lanes),
        ] {
            let mut out = vec![0.0; xs.len()];
            lanes(&xs, &mut out);
            for (&x, &o) in xs.iter().zip(&out) {
                assert!(
                    o.to_bits() == f(x).to_bits() || o.is_nan() && f(x).is_nan(),
                    "{x:e}"
                );
            }
        }
    }

    /// Many more random arguments (run by hand: `cargo test --release -p animat-genomes --
    /// --ignored exp_log`; 3 x 10^8 logarithms and 4 x 10^8 exponentials took about half a
    /// minute here).
    #[test]
    #[ignore]
    fn many_random_arguments() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2020);
        for _ in 0..100 {
            let xs: Vec<f64> = (0..1_000_000)
                .flat_map(|_| {
                    let u = rng.random::<f64>();
                    [
                        f64::from_bits(rng.random::<u64>() >> 1),
                        1.0 / (2.0 - 2.0 * u),
                        2.0 * u,
                    ]
                })
                .collect();
            check("ln", &xs, ln, f64::ln);
            let xs: Vec<f64> = xs
                .iter()
                .map(|x| x.ln() / 21.0)
                .chain((0..1_000_000).map(|_| (rng.random::<f64>() - 0.5) * 1400.0))
                .collect();
            check("exp", &xs, exp, f64::exp);
        }
    }

    /// Values glibc 2.36 gave on the reference machine (AMD EPYC with FMA), so that a machine
    /// with another C library still checks the port against the reference bits.
    #[test]
    fn reference_values() {
        for (x, ln_bits, exp_bits) in REFERENCE {
            let x = f64::from_bits(x);
            assert_eq!(ln(x).to_bits(), ln_bits, "ln({x:e})");
            assert_eq!(exp(x).to_bits(), exp_bits, "exp({x:e})");
        }
    }

    /// (x, ln x, exp x) as bits, from glibc 2.36 on the reference machine.
    #[rustfmt::skip]
    const REFERENCE: [(u64, u64, u64); 25] = [
        (0x000012688b70e62b, 0xc0864e69394d9508, 0x3ff0000000000000),
        (0x3fe0000000000000, 0xbfe62e42fefa39ef, 0x3ffa61298e1e069c),
        (0x3fee000000000000, 0xbfb08598b59e3a07, 0x40046dc04f4e5338),
        (0x3feeb851eb851eb8, 0xbfa4e69ed6d80eb3, 0x4004e4c11ee37254),
        (0x3ff0000000000000, 0x0000000000000000, 0x4005bf0a8b145769),
        (0x3ff07ae147ae147b, 0x3f9e44a9a3bed66b, 0x40066895344fcdcc),
        (0x3ff10902de00d1b7, 0x3fb00ca72a7e9045, 0x40073322e00c376f),
        (0x3ff8000000000000, 0x3fd9f323ecbf984c, 0x4011ed3fe64fc541),
        (0x4000000000000000, 0x3fe62e42fefa39ef, 0x401d8e64b8d4ddae),
        (0x400d99999999999a, 0x3ff4eeee650ae550, 0x4044394144eeec81),
        (0x3ffc000000000000, 0x3fe1e85f5e7040d0, 0x401704b6905bacbf),
        (0x3fa0000000000000, 0xc00bb9d3beb8c86b, 0x3ff08205601127ed),
        (0x3e112e0be826d695, 0xc034b927f32bffb8, 0x3ff000000044b830),
        (0x3fe6666666666666, 0xbfd6d3c324e13f50, 0x40001c2a61268987),
        (0x4034000000000000, 0x4007f7427b73e391, 0x41bceb088b68e804),
        (0x3ff3eecf89059360, 0x3fcc21c56c6e4676, 0x400bce4974568c4e),
        (0x3ff7bcb8116f23ee, 0x3fd93ebc1a80a9c3, 0x4011a27b7430c9d0),
        (0x3ff97239c6c3047f, 0x3fddb1ce89e178f2, 0x40139f621ba3fb85),
        (0x3ffe288d7f5db50c, 0x3fe448b45f085948, 0x401a57c1a146211a),
        (0x3ff7ad3fc69bae32, 0x3fd914f8c8064b30, 0x40119176c6db643b),
        (0x3ffd83afb61ec2c4, 0x3fe397e043417371, 0x40194db4e0556268),
        (0x3fadb38beb9086e0, 0xc006c6ed243a4a2e, 0x3ff0f4a354a5b517),
        (0x3fedccc2f63529c2, 0xbfb23c4bd340c487, 0x40044d248f86c55e),
        (0x3ffe2ffa6cff07a8, 0x3fe4509468844f58, 0x401a63fe34446bf6),
        (0x3ff4c46648351904, 0x3fd0b0b547d79585, 0x400d4b52cf690aed),
    ];
}
