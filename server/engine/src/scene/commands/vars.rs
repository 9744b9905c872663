//! GenCase's variable commands, in `<predefinition>` or among the drawing commands: `newvar`,
//! `newvarcte` (a constant), `setvar`, `delvar`, `exportvar`, and their text forms `newvarstr`,
//! `newvarstrcte`, `setvarstr`. Every attribute but the cosmetic ones (`_rem`, `_print`,
//! `comment`) defines one variable from an expression (`super::super::expr`), left to right.

use crate::scene::xml::{El, Result};

/// The variable commands, in `<predefinition>` and among the drawing commands.
pub(super) const VARIABLE_COMMANDS: &[&str] = &[
    "newvar",
    "newvarcte",
    "setvar",
    "delvar",
    "exportvar",
    "newvarstr",
    "newvarstrcte",
    "setvarstr",
];

/// Runs `<predefinition>`: variable commands only.
pub fn read_predefinition(el: &El) -> Result<()> {
    el.check_attrs(&[])?;
    for c in el.children()? {
        if !run(&c)? {
            c.soft(crate::scene::xml::unknown_element(&c, el, VARIABLE_COMMANDS));
        }
    }
    Ok(())
}

/// Runs `c` if it is a variable command; false otherwise.
pub(super) fn run(c: &El) -> Result<bool> {
    let name = c.name();
    let (numeric, constant) = match name {
        "newvar" | "setvar" => (true, false),
        "newvarcte" => (true, true),
        "newvarstr" | "setvarstr" => (false, false),
        "newvarstrcte" => (false, true),
        "delvar" => {
            let pattern = c.raw_attr("vars").unwrap_or("");
            let mut v = c.ctx.vars.borrow_mut();
            for p in pattern.split(',').map(str::trim).filter(|p| !p.is_empty()) {
                v.delete(p);
            }
            return Ok(true);
        }
        // Exported variables are visible to the whole case in surfzone: nothing to do.
        "exportvar" | "varssave" | "varsload" => return Ok(true),
        _ => return Ok(false),
    };
    for a in c.node.attributes() {
        let var = a.name();
        if var.starts_with('_') || ["comment", "cmt", "if", "active"].contains(&var) {
            continue;
        }
        let raw = a.value();
        let result = if numeric {
            let expr = raw.trim().trim_start_matches('#');
            let v = c.ctx.vars.borrow().eval(expr);
            v.and_then(|v| c.ctx.vars.borrow_mut().set(var, v, constant))
        } else {
            let s = c.ctx.vars.borrow().interpolate(raw);
            s.and_then(|s| c.ctx.vars.borrow_mut().set_string(var, s, constant))
        };
        if let Err(why) = result {
            return Err(c.attr_err(var, format!("<{name}> {var}=\"{raw}\": GenCase expression: {why}")));
        }
    }
    Ok(true)
}
