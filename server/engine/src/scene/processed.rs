//! GenCase-processed cases. GenCase writes the case it built back into `<execution>`: the
//! particle counts (`<particles np nb nbf>` with one `<fixed>`, `<moving>`, `<floating>` or
//! `<fluid>` per mk, each with its `count`), the derived constants, the motion and the shape
//! files. surfzone rebuilds the particles from `<casedef>` as for any case, and compares its
//! counts with GenCase's: a difference is an error naming the mk, since the run would not be
//! the one the user prepared (a free check of surfzone's GenCase parity on every such file).

use super::xml::{El, Result};
use crate::particles::{Kind, Particles};

pub(super) fn check_counts(el: &El, p: &Particles, fluidcount: u16) -> Result<()> {
    el.check_attrs(&["np", "nb", "nbf", "mkboundfirst", "mkfluidfirst"])?;
    let count = |f: &dyn Fn(Kind, u16) -> bool| (0..p.len()).filter(|&i| f(p.kind[i], p.mk[i])).count();
    let ours_np = p.len();
    let ours_nb = count(&|k, _| !k.is_fluid());
    let ours_nbf = count(&|k, _| k == Kind::Fixed);
    for (attr, ours, what) in [
        ("np", ours_np, "particles"),
        ("nb", ours_nb, "boundary particles"),
        ("nbf", ours_nbf, "fixed boundary particles"),
    ] {
        if let Some(theirs) = el.opt_i64(attr)?
            && theirs != ours as i64
        {
            el.soft(el.attr_err(
                attr,
                format!(
                    "<particles {attr}=\"{theirs}\">: GenCase made {theirs} {what}, surfzone builds {ours} from <casedef>"
                ),
            ));
        }
    }
    for c in el.children()? {
        let (kind_ok, mk, label): (fn(Kind) -> bool, Option<i64>, &str) = match c.name() {
            "fixed" => (|k| k == Kind::Fixed, c.opt_i64("mkbound")?, "mkbound"),
            "moving" => (|k| k == Kind::Moving, c.opt_i64("mkbound")?, "mkbound"),
            "floating" => (|k| !k.is_fluid(), c.opt_i64("mkbound")?, "mkbound"),
            "fluid" => (Kind::is_fluid, c.opt_i64("mkfluid")?, "mkfluid"),
            _ => continue,
        };
        let (Some(m), Some(theirs)) = (mk, c.opt_i64("count")?) else {
            continue;
        };
        let mk_out = if label == "mkfluid" {
            m + 1
        } else {
            m + fluidcount as i64 + 1
        };
        let ours = count(&|k, pm| kind_ok(k) && pm as i64 == mk_out);
        if ours as i64 != theirs {
            c.soft(c.attr_err(
                "count",
                format!(
                    "<{} {label}=\"{m}\" count=\"{theirs}\">: GenCase made {theirs} particles of {label} {m}, surfzone builds {ours}",
                    c.name()
                ),
            ));
        }
    }
    Ok(())
}
