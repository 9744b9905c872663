//! GenCase's variables and expressions (`<predefinition>`, `<newvar>`, `<newvarcte>`, `<setvar>`,
//! `<delvar>`, and `#expression` in any attribute), after DualSPHysics's GenCase template
//! (`doc/xml_format/GenCase_CaseTemplate.xml`, "Variables").
//!
//! All arithmetic is in double precision, as GenCase's: `1/2` is 0.5. The grammar, lowest
//! precedence first: `a || b`, `a && b`, comparisons (`== != < <= > >=`, true 1 and false 0),
//! `+ -`, `* / %`, `^` (power, right-associative), unary `- + !`, and primaries: numbers, names,
//! `name[expr]` (GenCase's arrays: `x[1+1]` is the variable `x2`), calls and parentheses. The
//! functions are those of the template: `eval(c,a,b)` (a where c ≠ 0, else b), `pi() e()`,
//! `float int floor ceil round abs sqrt exp log log10 pow fmod fmodr min max`, the trigonometric
//! functions in radians and in degrees (`sindg cosdg tandg`), the hyperbolic and inverse ones,
//! `atan2`, `wavelength(g, depth, period)` (linear dispersion, ω² = g k tanh(k d)) and
//! `roundpos(pos, posmin, dp)` with `roundposx/y/z(pos)` on the case's lattice. GenCase's random
//! functions are refused: a case's geometry should not depend on a seed surfzone cannot match.
//! Names are case-insensitive (DualSPHysics's own variable example writes `Hdp` and uses `hdp`),
//! `true` and `false` are 1 and 0, and `@@` is `&&` (the form that needs no escaping in XML).

use std::collections::{HashMap, HashSet};

/// The variables defined so far, with the lattice the `roundpos*` functions snap to.
#[derive(Debug, Clone, Default)]
pub struct Vars {
    values: HashMap<String, f64>,
    strings: HashMap<String, String>,
    constants: HashSet<String>,
    /// The lattice origin and spacing, once `<definition>` has been read.
    pub lattice: Option<([f64; 3], f64)>,
}

impl Vars {
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values.get(&name.to_ascii_lowercase()).copied()
    }

    /// Defines or redefines a variable; a constant cannot change.
    pub fn set(&mut self, name: &str, v: f64, constant: bool) -> Result<(), String> {
        let name = name.to_ascii_lowercase();
        let name = name.as_str();
        if self.constants.contains(name) {
            return Err(format!("'{name}' is a constant (newvarcte) and cannot change"));
        }
        self.values.insert(name.to_string(), v);
        if constant {
            self.constants.insert(name.to_string());
        }
        Ok(())
    }

    pub fn set_string(&mut self, name: &str, v: String, constant: bool) -> Result<(), String> {
        let name = name.to_ascii_lowercase();
        let name = name.as_str();
        if self.constants.contains(name) {
            return Err(format!("'{name}' is a constant (newvarstrcte) and cannot change"));
        }
        self.strings.insert(name.to_string(), v);
        if constant {
            self.constants.insert(name.to_string());
        }
        Ok(())
    }

    /// Deletes the variables matching a pattern (`*` any run, `?` one character).
    pub fn delete(&mut self, pattern: &str) {
        let pattern = pattern.to_ascii_lowercase();
        let pattern = pattern.as_str();
        self.values.retain(|k, _| !glob(pattern, k));
        self.strings.retain(|k, _| !glob(pattern, k));
        self.constants.retain(|k| !glob(pattern, k));
    }

    /// Evaluates an expression with these variables.
    pub fn eval(&self, text: &str) -> Result<f64, String> {
        let toks = tokenize(text)?;
        let mut p = Parser {
            toks: &toks,
            at: 0,
            vars: self,
        };
        let v = p.or()?;
        if p.at != toks.len() {
            return Err(format!("unexpected '{}' in \"{}\"", toks[p.at].show(), text.trim()));
        }
        if !v.is_finite() {
            return Err(format!("\"{}\" is not a finite number ({v})", text.trim()));
        }
        Ok(v)
    }

    /// A text with each `[expr]` replaced by its value (or a string variable's text), as
    /// GenCase's `newvarstr` and `printf` write them.
    pub fn interpolate(&self, text: &str) -> Result<String, String> {
        let mut out = String::new();
        let mut rest = text;
        while let Some(i) = rest.find('[') {
            out.push_str(&rest[..i]);
            let Some(j) = rest[i..].find(']') else {
                return Err(format!("'[' without ']' in \"{text}\""));
            };
            let inner = &rest[i + 1..i + j];
            match self.strings.get(&inner.trim().to_ascii_lowercase()) {
                Some(s) => out.push_str(s),
                None => out.push_str(&format_value(self.eval(inner)?)),
            }
            rest = &rest[i + j + 1..];
        }
        out.push_str(rest);
        Ok(out)
    }

    /// A message with each `#expr#` replaced by its value (GenCase's `printf` and `abort`); a
    /// part that does not evaluate is kept as written.
    pub fn interpolate_hash(&self, text: &str) -> String {
        let parts: Vec<&str> = text.split('#').collect();
        let mut out = String::new();
        for (k, part) in parts.iter().enumerate() {
            if k % 2 == 1 && k + 1 < parts.len() {
                match self.eval(part) {
                    Ok(v) => out.push_str(&format_value(v)),
                    Err(_) => {
                        out.push('#');
                        out.push_str(part);
                        out.push('#');
                    }
                }
            } else {
                out.push_str(part);
            }
        }
        out.replace("\\n", "\n")
    }

    fn names(&self) -> Vec<&str> {
        self.values.keys().map(String::as_str).collect()
    }
}

/// A value as an attribute: the shortest text that reads back to the same double.
pub fn format_value(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

fn glob(pattern: &str, name: &str) -> bool {
    fn m(p: &[u8], n: &[u8]) -> bool {
        match (p.first(), n.first()) {
            (None, None) => true,
            (Some(b'*'), _) => m(&p[1..], n) || (!n.is_empty() && m(p, &n[1..])),
            (Some(b'?'), Some(_)) => m(&p[1..], &n[1..]),
            (Some(a), Some(b)) if a == b => m(&p[1..], &n[1..]),
            _ => false,
        }
    }
    m(pattern.trim().as_bytes(), name.as_bytes())
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Op(&'static str),
}

impl Tok {
    fn show(&self) -> String {
        match self {
            Tok::Num(v) => v.to_string(),
            Tok::Name(n) => n.clone(),
            Tok::Op(o) => o.to_string(),
        }
    }
}

const OPS: &[&str] = &[
    "||", "&&", "@@", "==", "!=", "<=", ">=", "<", ">", "+", "-", "*", "/", "%", "^", "!", "(", ")", "[", "]", ",",
];

fn tokenize(text: &str) -> Result<Vec<Tok>, String> {
    let b = text.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let s = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    i = j;
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let t = &text[s..i];
            out.push(Tok::Num(t.parse().map_err(|_| format!("'{t}' is not a number"))?));
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let s = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push(Tok::Name(text[s..i].to_string()));
        } else if let Some(op) = OPS.iter().find(|o| text[i..].starts_with(**o)) {
            out.push(Tok::Op(op));
            i += op.len();
        } else {
            let ch = text[i..].chars().next().unwrap_or('?');
            return Err(format!("'{ch}' is not part of GenCase's expression language"));
        }
    }
    Ok(out)
}

struct Parser<'t> {
    toks: &'t [Tok],
    at: usize,
    vars: &'t Vars,
}

fn truth(v: f64) -> f64 {
    if v != 0.0 { 1.0 } else { 0.0 }
}

impl Parser<'_> {
    fn peek_op(&self) -> Option<&'static str> {
        match self.toks.get(self.at) {
            Some(Tok::Op(o)) => Some(o),
            _ => None,
        }
    }

    fn eat(&mut self, op: &str) -> bool {
        if self.peek_op() == Some(op) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, op: &str) -> Result<(), String> {
        if self.eat(op) {
            Ok(())
        } else {
            Err(match self.toks.get(self.at) {
                Some(t) => format!("expected '{op}', found '{}'", t.show()),
                None => format!("expected '{op}' at the end"),
            })
        }
    }

    fn or(&mut self) -> Result<f64, String> {
        let mut v = self.and()?;
        while self.eat("||") {
            let r = self.and()?;
            v = truth(truth(v) + truth(r));
        }
        Ok(v)
    }

    fn and(&mut self) -> Result<f64, String> {
        let mut v = self.cmp()?;
        while self.eat("&&") || self.eat("@@") {
            let r = self.cmp()?;
            v = truth(v) * truth(r);
        }
        Ok(v)
    }

    fn cmp(&mut self) -> Result<f64, String> {
        let mut v = self.sum()?;
        while let Some(op @ ("==" | "!=" | "<" | "<=" | ">" | ">=")) = self.peek_op() {
            self.at += 1;
            let r = self.sum()?;
            let t = match op {
                "==" => v == r,
                "!=" => v != r,
                "<" => v < r,
                "<=" => v <= r,
                ">" => v > r,
                _ => v >= r,
            };
            v = if t { 1.0 } else { 0.0 };
        }
        Ok(v)
    }

    fn sum(&mut self) -> Result<f64, String> {
        let mut v = self.product()?;
        loop {
            if self.eat("+") {
                v += self.product()?;
            } else if self.eat("-") {
                v -= self.product()?;
            } else {
                return Ok(v);
            }
        }
    }

    fn product(&mut self) -> Result<f64, String> {
        let mut v = self.unary()?;
        loop {
            if self.eat("*") {
                v *= self.unary()?;
            } else if self.eat("/") {
                v /= self.unary()?;
            } else if self.eat("%") {
                v %= self.unary()?;
            } else {
                return Ok(v);
            }
        }
    }

    /// Signs bind looser than `^`: `-2^2` is −4.
    fn unary(&mut self) -> Result<f64, String> {
        if self.eat("-") {
            return Ok(-self.unary()?);
        }
        if self.eat("+") {
            return self.unary();
        }
        if self.eat("!") {
            return Ok(1.0 - truth(self.unary()?));
        }
        self.power()
    }

    fn power(&mut self) -> Result<f64, String> {
        let b = self.primary()?;
        if self.eat("^") {
            let e = self.unary()?;
            return Ok(b.powf(e));
        }
        Ok(b)
    }

    fn primary(&mut self) -> Result<f64, String> {
        let Some(t) = self.toks.get(self.at).cloned() else {
            return Err("the expression ends too soon".into());
        };
        self.at += 1;
        match t {
            Tok::Num(v) => Ok(v),
            Tok::Op("(") => {
                let v = self.or()?;
                self.expect(")")?;
                Ok(v)
            }
            Tok::Name(name) => {
                if self.eat("(") {
                    let mut args = Vec::new();
                    if !self.eat(")") {
                        loop {
                            args.push(self.or()?);
                            if self.eat(")") {
                                break;
                            }
                            self.expect(",")?;
                        }
                    }
                    return self.call(&name, &args);
                }
                let full = if self.eat("[") {
                    let i = self.or()?;
                    self.expect("]")?;
                    format!("{name}{}", format_value(i))
                } else {
                    name
                };
                if let Some(v) = self.vars.get(&full) {
                    return Ok(v);
                }
                match full.to_ascii_lowercase().as_str() {
                    "true" => return Ok(1.0),
                    "false" => return Ok(0.0),
                    _ => {}
                }
                Err({
                    let names = self.vars.names();
                    match super::xml::closest(&full, &names) {
                        Some(b) => format!("no variable '{full}' (did you mean '{b}'?)"),
                        None => format!("no variable '{full}' is defined here"),
                    }
                })
            }
            Tok::Op(o) => Err(format!("unexpected '{o}'")),
        }
    }

    fn call(&self, name: &str, a: &[f64]) -> Result<f64, String> {
        let n = |k: usize| -> Result<(), String> {
            if a.len() == k {
                Ok(())
            } else {
                Err(format!("{name}() takes {k} arguments, given {}", a.len()))
            }
        };
        let one = |f: fn(f64) -> f64| -> Result<f64, String> {
            n(1)?;
            Ok(f(a[0]))
        };
        let two = |f: fn(f64, f64) -> f64| -> Result<f64, String> {
            n(2)?;
            Ok(f(a[0], a[1]))
        };
        let snap = |axis: usize| -> Result<f64, String> {
            n(1)?;
            let (pmin, dp) = self
                .vars
                .lattice
                .ok_or_else(|| format!("{name}() needs the lattice: use it after <definition>"))?;
            Ok(round_pos(a[0], pmin[axis], dp))
        };
        match name {
            "eval" => {
                n(3)?;
                Ok(if a[0] != 0.0 { a[1] } else { a[2] })
            }
            "pi" => n(0).map(|_| std::f64::consts::PI),
            "e" => n(0).map(|_| std::f64::consts::E),
            "float" => one(|x| x),
            "int" => one(f64::trunc),
            "floor" => one(f64::floor),
            "ceil" => one(f64::ceil),
            "round" => one(f64::round),
            "abs" => one(f64::abs),
            "sqrt" => one(f64::sqrt),
            "exp" => one(f64::exp),
            "log" => one(f64::ln),
            "log10" => one(f64::log10),
            "sin" => one(f64::sin),
            "cos" => one(f64::cos),
            "tan" => one(f64::tan),
            "sindg" => one(|x| x.to_radians().sin()),
            "cosdg" => one(|x| x.to_radians().cos()),
            "tandg" => one(|x| x.to_radians().tan()),
            "sinh" => one(f64::sinh),
            "cosh" => one(f64::cosh),
            "tanh" => one(f64::tanh),
            "asin" => one(f64::asin),
            "acos" => one(f64::acos),
            "atan" => one(f64::atan),
            "atan2" => two(f64::atan2),
            "pow" => two(f64::powf),
            "fmod" => two(|x, y| x % y),
            // The remainder with the divisor's sign (Python's %), for wrapping phases.
            "fmodr" => two(|x, y| x - y * (x / y).floor()),
            "min" | "max" => {
                if a.is_empty() {
                    return Err(format!("{name}() needs at least one argument"));
                }
                Ok(a.iter()
                    .copied()
                    .fold(a[0], if name == "min" { f64::min } else { f64::max }))
            }
            "wavelength" => {
                n(3)?;
                wavelength(a[0], a[1], a[2])
            }
            "roundpos" => {
                n(3)?;
                Ok(round_pos(a[0], a[1], a[2]))
            }
            "roundposx" => snap(0),
            "roundposy" => snap(1),
            "roundposz" => snap(2),
            "randinit" | "rand" | "randint" => Err(format!(
                "{name}(): GenCase's random numbers are not implemented (a geometry from a seed surfzone cannot reproduce)"
            )),
            _ => Err(format!("no function {name}() in GenCase's expression language")),
        }
    }
}

/// The lattice node nearest `pos` along one axis (GenCase's rounding: halves away from zero).
fn round_pos(pos: f64, posmin: f64, dp: f64) -> f64 {
    let t = (pos - posmin) / dp;
    let k = if t >= 0.0 { (t + 0.5).floor() } else { (t - 0.5).ceil() };
    posmin + k * dp
}

/// Linear waves' length at depth d and period T: ω² = g k tanh(k d), solved by Newton's method.
fn wavelength(g: f64, d: f64, period: f64) -> Result<f64, String> {
    if !(g > 0.0 && d > 0.0 && period > 0.0) {
        return Err(format!(
            "wavelength({g}, {d}, {period}): gravity, depth and period must be > 0"
        ));
    }
    let w = 2.0 * std::f64::consts::PI / period;
    let mut k = w * w / g / (w * w * d / g).sqrt().tanh().max(1e-12);
    for _ in 0..100 {
        let t = (k * d).tanh();
        let f = g * k * t - w * w;
        let df = g * t + g * k * d * (1.0 - t * t);
        let step = f / df;
        k -= step;
        if step.abs() < 1e-15 * k {
            break;
        }
    }
    Ok(2.0 * std::f64::consts::PI / k)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars() -> Vars {
        let mut v = Vars::default();
        v.set("Dp", 0.01, false).unwrap();
        v.set("x1", 11.0, false).unwrap();
        v.set("x2", 22.0, false).unwrap();
        v.set("H", 0.3, true).unwrap();
        v
    }

    #[test]
    fn arithmetic_is_double_precision_with_precedence() {
        let v = vars();
        assert_eq!(v.eval("1/2").unwrap(), 0.5);
        assert_eq!(v.eval("(Dp+2)*2.8").unwrap(), (0.01 + 2.0) * 2.8);
        assert_eq!(v.eval("-2^2").unwrap(), -4.0);
        assert_eq!(v.eval("2^3^2").unwrap(), 512.0);
        assert_eq!(v.eval("x[1]+x[1+1]").unwrap(), 33.0);
        assert_eq!(v.eval("1.5e-2*2").unwrap(), 0.03);
    }

    #[test]
    fn comparisons_and_eval() {
        let v = vars();
        assert_eq!(v.eval("eval(H>0.2,1,2)").unwrap(), 1.0);
        assert_eq!(v.eval("eval(H>0.2 && Dp<0.001,1,2)").unwrap(), 2.0);
        assert_eq!(v.eval("Dp!=0.1==(1||0)").unwrap(), 1.0);
        assert_eq!(v.eval("max(1,5,3)+min(4,2)").unwrap(), 7.0);
    }

    #[test]
    fn functions_of_the_template() {
        let mut v = vars();
        assert!((v.eval("sindg(30)").unwrap() - 0.5).abs() < 1e-15);
        assert_eq!(v.eval("fmodr(-1,3)").unwrap(), 2.0);
        // Linear dispersion: T 1.2 s in 0.3 m of water, L = 1.8085 m (tables of tanh).
        let l = v.eval("wavelength(9.81,0.3,1.2)").unwrap();
        let k = 2.0 * std::f64::consts::PI / l;
        let w = 2.0 * std::f64::consts::PI / 1.2;
        assert!((9.81 * k * (k * 0.3).tanh() - w * w).abs() < 1e-9);
        v.lattice = Some(([0.0, 0.0, -0.05], 0.02));
        assert!((v.eval("roundposz(0.111)").unwrap() - 0.11).abs() < 1e-12);
        assert!(v.eval("rand(1)").unwrap_err().contains("not implemented"));
    }

    #[test]
    fn errors_name_the_problem() {
        let v = vars();
        assert!(v.eval("Dpp*2").unwrap_err().contains("did you mean 'dp'"));
        assert_eq!(v.eval("DP*2").unwrap(), 0.02, "names are case-insensitive");
        assert_eq!(v.eval("true @@ (H<1 || false)").unwrap(), 1.0);
        assert!(v.eval("2*").unwrap_err().contains("ends too soon"));
        assert!(v.eval("foo(1)").unwrap_err().contains("no function foo()"));
        assert!(v.eval("1/0").unwrap_err().contains("not a finite number"));
        let mut v = v;
        assert!(v.set("H", 1.0, false).unwrap_err().contains("constant"));
        v.delete("x?");
        assert!(v.get("x1").is_none() && v.get("Dp").is_some());
    }

    #[test]
    fn interpolation_and_values() {
        let mut v = vars();
        v.set_string("Name", "flume".into(), false).unwrap();
        assert_eq!(v.interpolate("[Name]_[Dp*100]").unwrap(), "flume_1");
        assert_eq!(format_value(0.1 + 0.2), "0.30000000000000004");
        assert_eq!(format_value(3.0), "3");
    }
}
