//! Native code for [`Program::eval`](super::Program::eval): Cranelift translates the
//! instruction list into one machine-code function `fn(slots, out)`, each instruction
//! an SSA value (registers allocated by Cranelift, no dispatch per instruction).
//!
//! The translation keeps every floating-point operation of the interpreter, in the
//! same order, so the values are the same bit for bit: `+`, `×` and `√` are the IEEE
//! instructions, `x^n` is the interpreter's `powi` unrolled (the square-and-multiply
//! of compiler-builtins' `__powidf2`: the product of the repeated squares, lowest bit
//! first, `1/…` for a negative n), and every other function is a call of the very Rust
//! function the interpreter calls (`f64::sin`, `f64::powf`, [`Func::eval`], …).

use cranelift_codegen::ir::{types::F64, AbiParam, FuncRef, InstBuilder, MemFlagsData, Signature, Value};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, Linkage, Module};

use super::Ins;
use crate::expr::Func;

type Entry = unsafe extern "C" fn(*const f64, *mut f64);

/// A program's machine code and the memory it lives in.
pub(super) struct Code {
    module: Option<JITModule>,
    entry: Entry,
}

// SAFETY: after `finalize_definitions` the module is only kept to free its memory on
// drop; the code is immutable and reads and writes only the memory passed to it.
unsafe impl Send for Code {}
// SAFETY: as above; calls share nothing but the (read-only) code.
unsafe impl Sync for Code {}

impl std::fmt::Debug for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Code")
    }
}

impl Drop for Code {
    fn drop(&mut self) {
        if let Some(m) = self.module.take() {
            // SAFETY: `entry` dies with `self`: no pointer into the module outlives it.
            unsafe { m.free_memory() }
        }
    }
}

impl Code {
    /// Runs the program.
    ///
    /// # Safety
    /// `slots` must hold every slot the program loads and `out` one value per output.
    pub(super) unsafe fn call(&self, slots: *const f64, out: *mut f64) {
        unsafe { (self.entry)(slots, out) }
    }
}

/// The functions of one argument the code calls, by symbol.
const UNARY: [(&str, extern "C" fn(f64) -> f64); 10] = [
    ("eomgen_sin", sin),
    ("eomgen_cos", cos),
    ("eomgen_tan", tan),
    ("eomgen_exp", exp),
    ("eomgen_log", log),
    ("eomgen_asin", asin),
    ("eomgen_acos", acos),
    ("eomgen_sign", sign),
    ("eomgen_abs", abs),
    ("eomgen_atan2_1", atan2_1),
];

extern "C" fn sin(x: f64) -> f64 {
    x.sin()
}
extern "C" fn cos(x: f64) -> f64 {
    x.cos()
}
extern "C" fn tan(x: f64) -> f64 {
    x.tan()
}
extern "C" fn exp(x: f64) -> f64 {
    x.exp()
}
extern "C" fn log(x: f64) -> f64 {
    x.ln()
}
extern "C" fn asin(x: f64) -> f64 {
    Func::Asin.eval(&[x])
}
extern "C" fn acos(x: f64) -> f64 {
    Func::Acos.eval(&[x])
}
extern "C" fn sign(x: f64) -> f64 {
    Func::Sign.eval(&[x])
}
extern "C" fn abs(x: f64) -> f64 {
    Func::Abs.eval(&[x])
}
/// `Ins::Fun(Atan2, a)` never comes out of the compiler; the interpreter would panic.
extern "C" fn atan2_1(_: f64) -> f64 {
    f64::NAN
}
extern "C" fn powf(x: f64, y: f64) -> f64 {
    x.powf(y)
}
extern "C" fn atan2(y: f64, x: f64) -> f64 {
    y.atan2(x)
}

fn unary_symbol(f: Func) -> &'static str {
    match f {
        Func::Sin => "eomgen_sin",
        Func::Cos => "eomgen_cos",
        Func::Tan => "eomgen_tan",
        Func::Exp => "eomgen_exp",
        Func::Log => "eomgen_log",
        Func::Asin => "eomgen_asin",
        Func::Acos => "eomgen_acos",
        Func::Sign => "eomgen_sign",
        Func::Abs => "eomgen_abs",
        Func::Atan2 => "eomgen_atan2_1",
    }
}

/// Translates `ins` (registers numbered by instruction) into machine code that writes
/// register `outputs[i]` to `out[i]`; `optimize` asks Cranelift for `opt_level=speed`
/// (measured on the UR5's right-hand side, 878 instructions: the same speed of code as
/// `none` within the noise, the translation 10 % slower; the single-pass register
/// allocator translates 4 to 5× faster but its code is 1.6 to 2× slower).
pub(super) fn compile(ins: &[Ins], outputs: &[usize], optimize: bool) -> Result<Code, String> {
    let mut flags = settings::builder();
    let level = if optimize { "speed" } else { "none" };
    for (k, v) in [("opt_level", level), ("is_pic", "false"), ("use_colocated_libcalls", "false")] {
        flags.set(k, v).map_err(|e| format!("cranelift setting {k}: {e}"))?;
    }
    // Cranelift's IR verifier in debug builds (the tests) only: it costs 10 to 50 % of
    // the translation and checks what the translation here builds by construction.
    let verify = if cfg!(debug_assertions) { "true" } else { "false" };
    flags.set("enable_verifier", verify).map_err(|e| format!("cranelift setting enable_verifier: {e}"))?;
    let isa = cranelift_native::builder()
        .map_err(|e| format!("no native target: {e}"))?
        .finish(settings::Flags::new(flags))
        .map_err(|e| format!("cranelift target: {e}"))?;
    let mut jb = JITBuilder::with_isa(isa, default_libcall_names());
    for (name, f) in UNARY {
        jb.symbol(name, f as *const u8);
    }
    jb.symbol("eomgen_powf", powf as *const u8);
    jb.symbol("eomgen_atan2", atan2 as *const u8);
    let mut module = JITModule::new(jb);
    let result = translate(&mut module, ins, outputs);
    match result {
        Ok(entry) => Ok(Code { module: Some(module), entry }),
        Err(e) => {
            // SAFETY: nothing of the module was handed out.
            unsafe { module.free_memory() };
            Err(e)
        }
    }
}

fn translate(module: &mut JITModule, ins: &[Ins], outputs: &[usize]) -> Result<Entry, String> {
    let err = |e: cranelift_module::ModuleError| format!("cranelift: {e}");
    let ptr = module.target_config().pointer_type();
    let mut ctx = module.make_context();
    ctx.func.signature.params.extend([AbiParam::new(ptr), AbiParam::new(ptr)]);
    let mut one = module.make_signature();
    one.params.push(AbiParam::new(F64));
    one.returns.push(AbiParam::new(F64));
    let mut two = one.clone();
    two.params.push(AbiParam::new(F64));
    let mut fctx = FunctionBuilderContext::new();
    let mut b = FunctionBuilder::new(&mut ctx.func, &mut fctx);
    let block = b.create_block();
    b.append_block_params_for_function_params(block);
    b.switch_to_block(block);
    b.seal_block(block);
    let (slots, out) = (b.block_params(block)[0], b.block_params(block)[1]);
    let mut callees = Callees { refs: Vec::new(), one, two };
    let mem = MemFlagsData::trusted();
    // Each output is stored as soon as its register is computed, so that it need not
    // stay in a register (or be spilled) until the end.
    let mut stores: Vec<Vec<usize>> = vec![Vec::new(); ins.len()];
    for (i, &k) in outputs.iter().enumerate() {
        stores[k].push(i);
    }
    let mut r: Vec<Value> = Vec::with_capacity(ins.len());
    for (k, i) in ins.iter().enumerate() {
        let v = match *i {
            Ins::Const(v) => b.ins().f64const(v),
            Ins::Load(s) => b.ins().load(F64, mem, slots, offset(s)?),
            Ins::Add(x, y) => b.ins().fadd(r[x], r[y]),
            Ins::Mul(x, y) => b.ins().fmul(r[x], r[y]),
            Ins::PowI(x, n) => powi(&mut b, r[x], n),
            Ins::Sqrt(x) => b.ins().sqrt(r[x]),
            Ins::PowF(x, y) => callees.call(module, &mut b, "eomgen_powf", &[r[x], r[y]])?,
            Ins::Atan2(y, x) => callees.call(module, &mut b, "eomgen_atan2", &[r[y], r[x]])?,
            Ins::Sin(x) => callees.call(module, &mut b, "eomgen_sin", &[r[x]])?,
            Ins::Cos(x) => callees.call(module, &mut b, "eomgen_cos", &[r[x]])?,
            Ins::Tan(x) => callees.call(module, &mut b, "eomgen_tan", &[r[x]])?,
            Ins::Exp(x) => callees.call(module, &mut b, "eomgen_exp", &[r[x]])?,
            Ins::Log(x) => callees.call(module, &mut b, "eomgen_log", &[r[x]])?,
            Ins::Fun(f, x) => callees.call(module, &mut b, unary_symbol(f), &[r[x]])?,
        };
        r.push(v);
        for &o in &stores[k] {
            b.ins().store(mem, v, out, offset(o)?);
        }
    }
    b.ins().return_(&[]);
    b.finalize(module.target_config());
    let id = module.declare_function("eomgen_program", Linkage::Export, &ctx.func.signature).map_err(err)?;
    module.define_function(id, &mut ctx).map_err(err)?;
    module.clear_context(&mut ctx);
    module.finalize_definitions().map_err(err)?;
    let code = module.get_finalized_function(id);
    // SAFETY: the function was declared with the signature (pointer, pointer) → () in
    // the target's default calling convention, which is `extern "C"` on the host.
    Ok(unsafe { std::mem::transmute::<*const u8, Entry>(code) })
}

/// The byte offset of element `i` of an `f64` array.
fn offset(i: usize) -> Result<i32, String> {
    i.checked_mul(8).and_then(|o| i32::try_from(o).ok()).ok_or_else(|| format!("slot {i} out of range"))
}

/// `x^n` as the interpreter's `f64::powi` computes it (compiler-builtins `__powidf2`):
/// m = 1; for each bit of |n| from the lowest: m *= x if set, then x *= x; 1/m if n < 0.
/// The product with the initial 1 is left out (exact).
fn powi(b: &mut FunctionBuilder, x: Value, n: i32) -> Value {
    let mut bits = n.unsigned_abs();
    let (mut base, mut m) = (x, None);
    loop {
        if bits & 1 != 0 {
            m = Some(m.map_or(base, |m| b.ins().fmul(m, base)));
        }
        bits >>= 1;
        if bits == 0 {
            break;
        }
        base = b.ins().fmul(base, base);
    }
    let m = m.unwrap_or_else(|| b.ins().f64const(1.0));
    if n < 0 {
        let one = b.ins().f64const(1.0);
        b.ins().fdiv(one, m)
    } else {
        m
    }
}

/// The external functions declared in the function so far.
struct Callees {
    refs: Vec<(&'static str, FuncRef)>,
    one: Signature,
    two: Signature,
}

impl Callees {
    fn call(
        &mut self,
        module: &mut JITModule,
        b: &mut FunctionBuilder,
        name: &'static str,
        args: &[Value],
    ) -> Result<Value, String> {
        let f = match self.refs.iter().find(|(n, _)| *n == name) {
            Some(&(_, f)) => f,
            None => {
                let sig = if args.len() == 1 { &self.one } else { &self.two };
                let id = module.declare_function(name, Linkage::Import, sig).map_err(|e| format!("cranelift: {e}"))?;
                let f = module.declare_func_in_func(id, b.func);
                self.refs.push((name, f));
                f
            }
        };
        let call = b.ins().call(f, args);
        Ok(b.inst_results(call)[0])
    }
}
