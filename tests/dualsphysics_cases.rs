//! DualSPHysics's case files as users have them: what TinyXML and GenCase accept, every problem
//! in one reading, GenCase's variables and expressions, and GenCase's geometry commands with the
//! particle counts GenCase 4 (DualSPHysics 4.2's, commit cc3956a) gives on the same commands.
//! The scenes are our own; `cargo run --release -p surfzone-validation --example gencase_parity
//! -- GENCASE4` reruns the counts against the binary.

use surfzone_engine::Scene;

/// A 2D case at dp 0.05 over [-0.5, 2] × [-0.5, 1.5] with `commands` and one fluid particle at
/// (1.9, 1.4) (a case needs fluid), and `execution` extra inside <execution>.
fn case_with(commands: &str, execution: &str) -> String {
    format!(
        r##"<?xml version="1.0" encoding="UTF-8" ?>
<case>
  <casedef>
    <constantsdef>
      <lattice bound="1" fluid="1" />
      <gravity x="0" y="0" z="-9.81" />
      <rhop0 value="1000" />
      <hswl value="0.5" auto="false" />
      <gamma value="7" />
      <speedsystem value="0" auto="true" />
      <coefsound value="20" />
      <speedsound value="0" auto="true" />
      <coefh value="1.2" />
      <cflnumber value="0.2" />
    </constantsdef>
    <mkconfig boundcount="240" fluidcount="9" />
    <geometry>
      <definition dp="0.05">
        <pointmin x="-0.5" y="0" z="-0.5" />
        <pointmax x="2" y="0" z="1.5" />
      </definition>
      <commands>
        <mainlist>
{commands}
          <matrixreset />
          <setmkfluid mk="0" />
          <drawpoint x="1.9" y="0" z="1.4" />
        </mainlist>
      </commands>
    </geometry>
  </casedef>
  <execution>
{execution}
    <parameters>
      <parameter key="TimeMax" value="0.1" />
      <parameter key="TimeOut" value="0.05" />
    </parameters>
  </execution>
</case>
"##
    )
}

fn case(commands: &str) -> String {
    case_with(commands, "")
}

fn scene(xml: &str) -> Scene {
    match Scene::from_xml(xml, "case.xml") {
        Ok(s) => s,
        Err(e) => panic!("the scene should read:\n{e}"),
    }
}

fn err(xml: &str) -> String {
    match Scene::from_xml(xml, "case.xml") {
        Ok(_) => panic!("the scene should be refused"),
        Err(e) => e.to_string(),
    }
}

/// Particles of output mk `mk` (fluid mkfluid k is k + 1, boundary mkbound k is k + 10 here).
fn count_mk(s: &Scene, mk: u16) -> usize {
    (0..s.particles.len()).filter(|&i| s.particles.mk[i] == mk).count()
}

fn bound_count(commands: &str) -> usize {
    let s = scene(&case(commands));
    assert_eq!(s.n_fluid(), 1, "the fluid particle is drawn");
    s.n_boundary()
}

const TANK: &str = r##"<setdrawmode mode="full" /><setmkbound mk="0" />
<drawbox><boxfill>bottom | left | right</boxfill><point x="0" y="-1" z="0" /><size x="1" y="2" z="0.6" /></drawbox>"##;

const PROFILE: [(f64, f64); 4] = [(-0.2, 0.0), (0.8, 0.0), (1.0, 0.4), (1.0, 0.45)];

fn profile_at(y: f64) -> String {
    PROFILE
        .iter()
        .map(|(x, z)| format!(r##"<point x="{x}" y="{y}" z="{z}" />"##))
        .collect()
}

// ---- 1. What TinyXML and GenCase accept ----

#[test]
fn gencase_metadata_and_tinyxml_leniency_are_accepted_with_warnings() {
    let xml = case(&format!("<!-- the tank -- and its walls -->\n{TANK}"))
        .replace("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>", "<!-- written by hand -->\n<?xml version=\"1.0\" encoding=\"UTF-8\" ?>")
        .replace("<case>", r##"<case app="GenCase v5.4.354.01 (07-04-2025)" date="08-04-2025 01:58:27">"##)
        .replace(
            r##"<mkconfig boundcount="240" fluidcount="9" />"##,
            r##"<mkconfig boundcount="240" fluidcount="9"><mkorientfluid mk="0" orient="Xyz" /><mkorientbound mk="0" orient="Xyz" /></mkconfig>"##,
        )
        .replace(r##"<rhop0 value="1000" />"##, r##"<rhop0 value="1000" cmt="water, a &lt; in a comment attribute is fine" />"##)
        .replace(
            r##"<parameter key="TimeMax" value="0.1" />"##,
            r##"<parameter key="TimeMax" value="0.1" comment="TimeMax < 1 s" />"##,
        );
    let s = scene(&xml);
    assert_eq!(s.n_boundary(), 45);
    let w = s.warnings.join("\n");
    assert!(w.contains("'--' inside a comment"), "{w}");
    assert!(w.contains("declaration is not the first thing"), "{w}");
    assert!(w.contains("'<' inside a quoted attribute value"), "{w}");
}

#[test]
fn every_independent_problem_is_reported_at_once_with_its_line() {
    let xml = case_with(
        &format!(
            r##"{TANK}<drawbox zz="1"><boxfill>solid</boxfill><point x="0" y="0" z="0" /><size x="0.1" y="0" z="0.1" /></drawbox>
<drawellipsoid radius="1"><point x="0" y="0" z="0" /></drawellipsoid>"##
        ),
        r##"<special><chrono /></special>"##,
    );
    let e = err(&xml);
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 3, "{e}");
    assert!(lines[0].contains("unknown attribute 'zz'"), "{e}");
    assert!(
        lines[1]
            .contains("<drawellipsoid> inside <mainlist> is a DualSPHysics feature surfzone does not implement yet")
            && !lines[1].contains("did you mean"),
        "{e}"
    );
    assert!(lines[2].contains("<special><chrono> is a DualSPHysics feature"), "{e}");
    for l in lines {
        assert!(l.starts_with("case.xml:"), "{l}");
    }
}

#[test]
fn a_typo_still_names_the_closest_key_and_values_stay_checked() {
    let e = err(&case_with("", "").replace(r##"key="TimeOut""##, r##"key="TimeOutt""##));
    assert!(
        e.contains("unknown parameter key 'TimeOutt'") && e.contains("did you mean TimeOut?"),
        "{e}"
    );
    let e = err(&case(
        r##"<setmkbound mk="0" /><drawbox><boxfil>solid</boxfil></drawbox>"##,
    ));
    assert!(e.contains("did you mean <boxfill>"), "{e}");
}

#[test]
fn parameters_dualsphysics_reads_leniently_are_warnings() {
    let params = r##"<parameter key="Visco" value="" />
      <parameter key="Shifting" value="3" /><parameter key="ShiftTFS" value="2.5" />
      <parameter key="NoPenetration" value="1" /><parameter key="SlipMode" value="2" />
      <parameter key="TimeMax""##;
    let s = scene(&case(TANK).replace(r##"<parameter key="TimeMax""##, params));
    let w = s.warnings.join("\n");
    assert!(w.contains("parameter Visco has an empty value"), "{w}");
    assert!(w.contains("ShiftTFS 2.5 is not below 2"), "{w}");
    assert!(w.contains("NoPenetration 1 is ignored"), "{w}");
    assert!(w.contains("SlipMode is ignored"), "{w}");
    assert!(!s.params.no_penetration);
    assert_eq!(s.params.shift_tfs, 2.5);
}

#[test]
fn a_gencase_processed_case_is_rebuilt_and_its_counts_checked() {
    // GenCase 4 on this tank (45 boundary particles of mkbound 0, mk 10; 1 fluid of mk 1).
    let particles = r##"<particles np="46" nb="45" nbf="45" mkboundfirst="10" mkfluidfirst="1">
        <fixed mkbound="0" mk="10" begin="0" count="45" />
        <fluid mkfluid="0" mk="1" begin="45" count="1" />
      </particles>
      <constants><dp value="0.05" /></constants>
      <vtkout mkboundfirst="10" mkfluidfirst="1" />"##;
    scene(&case_with(TANK, particles));
    let wrong = particles
        .replace(r##"count="45""##, r##"count="44""##)
        .replace(r##"np="46""##, r##"np="47""##);
    let e = err(&case_with(TANK, &wrong));
    assert!(
        e.contains("<particles np=\"47\">: GenCase made 47 particles, surfzone builds 46"),
        "{e}"
    );
    assert!(
        e.contains("GenCase made 44 particles of mkbound 0, surfzone builds 45"),
        "{e}"
    );
}

// ---- 3. GenCase's language ----

#[test]
fn variables_and_expressions_build_the_same_tank() {
    let with_vars = r##"<newvarcte L="1" H="L*0.6" _rem="tank" />
<newvar x0="0" />
<setvar X0="x0" />
<setdrawmode mode="full" /><setmkbound mk="0" />
<drawbox><boxfill>bottom | left | right</boxfill><point x="#X0" y="-1" z="#eval(h>0.5, 0, 1)" /><size x="#l" y="2" z="#H" /></drawbox>
<setmkbound mk="1" if="#H<0.5" />
<drawpoint x="1.5" y="0" z="1" if="L @@ H>1" />"##;
    assert_eq!(bound_count(with_vars), 45);
    // <predefinition> feeds values everywhere, execution included.
    let xml = case_with(TANK, "")
        .replace(
            "<definition dp=\"0.05\">",
            "<predefinition><newvarcte tmax=\"0.2\" /></predefinition><definition dp=\"0.05\">",
        )
        .replace(
            r##"key="TimeMax" value="0.1""##,
            r##"key="TimeMax" value="#tmax*Dp*10""##,
        );
    assert!((scene(&xml).params.time_max - 0.1).abs() < 1e-12);
}

#[test]
fn expression_errors_are_named_as_gencase_expressions() {
    let e = err(&case(
        r##"<newvar L="1" /><setmkbound mk="0" /><drawpoint x="#LL*2" y="0" z="0" />"##,
    ));
    assert!(
        e.contains("GenCase expression: no variable 'LL' (did you mean 'l'?)"),
        "{e}"
    );
    let e = err(&case(r##"<newvarcte L="1" /><setvar L="2" />"##));
    assert!(e.contains("'l' is a constant"), "{e}");
    let e = err(&case(r##"<newvar a="1" /><abort if="a>0" text="a is #a#" />"##));
    assert!(e.contains("<abort>: a is 1"), "{e}");
}

#[test]
fn lists_run_with_times_from_expressions_and_resetdraw_resets() {
    let list = r##"<list name="post"><drawpoint x="0.1" y="0" z="1" /><move x="0.1" y="0" z="0" /></list>"##;
    let xml = case(
        r##"<newvar n="3" /><setmkbound mk="0" /><runlist name="post" times="#n" />
<resetdraw /><setmkbound mk="0" /><drawpoint x="0.1" y="0" z="1.2" />"##,
    )
    .replace("<mainlist>", &format!("{list}<mainlist>"));
    assert_eq!(scene(&xml).n_boundary(), 4);
}

// ---- 4. GenCase's geometry, against GenCase 4's counts on the same commands ----

#[test]
fn lines_and_points_equal_gencase4() {
    let line =
        r##"<setmkbound mk="0" /><drawline><point x="0" y="0" z="0" /><point x="1" y="0" z="0.37" /></drawline>"##;
    assert_eq!(bound_count(line), 26);
    let polyline = r##"<setmkbound mk="0" /><setlinebegin x="0" y="0" z="0" /><drawlineto x="0.5" y="0" z="0.2" /><drawlineto x="1.2" y="0" z="0.25" />"##;
    assert_eq!(bound_count(polyline), 32);
    let scaled = r##"<setmkbound mk="0" /><scale x="2" y="1" z="0.5" /><drawline><point x="0" y="0" z="0" /><point x="0.5" y="0" z="1" /></drawline>"##;
    assert_eq!(bound_count(scaled), 31);
}

#[test]
fn prism_masks_and_beaches_equal_gencase4() {
    let list = format!(
        r##"<setdrawmode mode="full" /><setmkbound mk="0" /><drawprism mask="1 | 2 | 6">{}{}</drawprism>"##,
        profile_at(-1.0),
        profile_at(1.0)
    );
    assert_eq!(bound_count(&list), 34);
    // One number is a bit mask: 35 = faces 1, 2 and 6.
    assert_eq!(bound_count(&list.replace("1 | 2 | 6", "35")), 34);
    let beach = format!(
        r##"<setdrawmode mode="full" /><setmkbound mk="0" /><drawbeach mask="1|2|6">{}</drawbeach>"##,
        profile_at(1.0)
    );
    assert_eq!(bound_count(&beach), 34);
    let quadri = r##"<setdrawmode mode="full" /><setmkbound mk="0" /><drawquadri><point x="0" y="-1" z="0" /><point x="1" y="-1" z="0.3" /><point x="1" y="1" z="0.3" /><point x="0" y="1" z="0" /></drawquadri>"##;
    assert_eq!(bound_count(quadri), 27);
    // A closed prism draws nothing in solid mode; a masked one draws its faces in every mode.
    let closed = format!(
        r##"<setmkbound mk="0" /><drawprism>{}{}</drawprism>"##,
        profile_at(-1.0),
        profile_at(1.0)
    );
    assert_eq!(bound_count_or_none(&closed), None);
    assert_eq!(bound_count(&list.replace(r##"<setdrawmode mode="full" />"##, "")), 34);
    // A closed prism given with its faces outward (the dike of DualSPHysics's AWAS example):
    // filled in full and solid mode.
    let dike = |mode: &str| {
        let outline = |y: f64| -> String {
            [(0.2, 0.0), (0.4, 0.5), (0.9, 0.5), (1.1, 0.0)]
                .iter()
                .map(|(x, z)| format!(r##"<point x="{x}" y="{y}" z="{z}" />"##))
                .collect()
        };
        format!(
            r##"<setdrawmode mode="{mode}" /><setmkbound mk="0" /><drawprism>{}{}</drawprism>"##,
            outline(-1.0),
            outline(1.0)
        )
    };
    assert_eq!(bound_count(&dike("full")), 169);
    assert_eq!(bound_count(&dike("solid")), 125);
    assert_eq!(bound_count(&dike("face")), 56);
    // A pyramid: its faces (face mode), its inside (solid mode), both (full mode).
    let pyramid = |mode: &str| {
        format!(
            r##"<setdrawmode mode="{mode}" /><setmkbound mk="0" /><drawpyramid mask="0"><point x="0.5" y="0" z="0.8" />
<point x="0" y="-0.5" z="0" /><point x="1" y="-0.5" z="0" /><point x="1" y="0.5" z="0" /><point x="0" y="0.5" z="0" /></drawpyramid>"##
        )
    };
    assert_eq!(bound_count(&pyramid("face")), 63);
    assert_eq!(bound_count(&pyramid("solid")), 149);
    assert_eq!(bound_count(&pyramid("full")), 193);
}

/// The boundary count of a scene that may draw no boundary at all (None then).
fn bound_count_or_none(commands: &str) -> Option<usize> {
    let s = scene(&case(commands));
    (s.n_boundary() > 0).then_some(s.n_boundary())
}

#[test]
fn turned_boxes_equal_gencase4() {
    let turned = |fill: &str| {
        format!(
            r##"<setdrawmode mode="full" /><setmkbound mk="0" /><move x="0.3" y="0" z="0.1" /><rotate ang="30" x="0" y="1" z="0" />
<drawbox><boxfill>{fill}</boxfill><point x="0" y="-1" z="0" /><size x="1" y="2" z="0.6" /></drawbox>"##
        )
    };
    assert_eq!(bound_count(&turned("bottom | left | right")), 52);
    assert_eq!(bound_count(&turned("solid")), 268);
}

#[test]
fn fills_and_redraws_equal_gencase4() {
    let fill = format!(
        r##"{TANK}<setmkfluid mk="1" /><fillpoint x="0.5" y="0" z="0.3"><modefill>void</modefill></fillpoint>"##
    );
    let s = scene(&case(&fill));
    assert_eq!((count_mk(&s, 2), s.n_boundary()), (1954, 45));
    let redraw = format!(r##"{TANK}<setmkbound mk="1" /><redraw mkbound="0" />"##);
    let s = scene(&case(&redraw));
    assert_eq!((count_mk(&s, 10), count_mk(&s, 11)), (0, 45));
}

/// `redrawnear` and `redrawnearbox` on the tank filled with fluid mk 1 (mk 2), each count
/// GenCase 4's on the same commands (`gencase_parity` reruns them): nodes of the target kind with
/// a border node among their 26 neighbours (8 in a 2D slice), read before any changes, one ring
/// per `times`; the box selects the nodes whose cell lies inside it.
#[test]
fn redraws_near_a_border_equal_gencase4() {
    let filled = format!(
        r##"{TANK}<setmkfluid mk="1" /><fillbox x="0.5" y="0" z="0.3"><modefill>void</modefill><point x="0" y="-1" z="0" /><size x="1" y="2" z="0.4" /></fillbox>"##
    );
    let after = |then: &str| {
        let s = scene(&case(&format!("{filled}{then}")));
        (count_mk(&s, 10), count_mk(&s, 11), count_mk(&s, 2))
    };
    assert_eq!(after(""), (45, 0, 133));
    let near = |attrs: &str| after(&format!(r##"<setmkbound mk="1" /><redrawnear {attrs} />"##)).1;
    assert_eq!(near(r#"targettp="fluid" bordertp="bound""#), 31);
    assert_eq!(near(r#"times="2" targettp="fluid" bordertp="bound""#), 58);
    assert_eq!(near(r#"targettp="void" bordertp="bound""#), 65);
    assert_eq!(near(r#"targettp="fluid" bordertp="void""#), 19);
    assert_eq!(
        near(r#"targettp="fluid" targetmk="1" bordertp="bound" bordermk="0""#),
        31
    );
    assert_eq!(near(r#"targettp="fluid" targetmk="0" bordertp="bound""#), 0);
    assert_eq!(
        after(r##"<setmkbound mk="1" /><redrawnear targettp="bound" bordertp="fluid" />"##),
        (8, 37, 133)
    );
    assert_eq!(
        after(r##"<setmkvoid /><redrawnear targettp="fluid" bordertp="bound" />"##),
        (45, 0, 102)
    );
    let boxed = |times: u32, p: (f64, f64), size: (f64, f64)| {
        after(&format!(
            r##"<setmkbound mk="1" /><redrawnearbox times="{times}" targettp="fluid" bordertp="bound"><point x="{}" y="-1" z="{}" /><size x="{}" y="2" z="{}" /></redrawnearbox>"##,
            p.0, p.1, size.0, size.1
        ))
        .1
    };
    assert_eq!(boxed(1, (0.0, 0.0), (0.5, 0.2)), 11);
    assert_eq!(boxed(3, (0.0, 0.0), (0.5, 0.2)), 27);
    assert_eq!(boxed(1, (0.03, 0.0), (0.49, 0.2)), 8);
    assert_eq!(boxed(1, (0.0, 0.0), (0.5, 0.16)), 10);
    assert_eq!(boxed(1, (0.0, 0.04), (0.5, 0.2)), 3);
    assert_eq!(boxed(1, (0.0251, 0.0), (0.4, 0.2)), 7);
    // `redrawbox`: the box's nodes (by their cells) holding the mk named, or the empty ones.
    let redrawbox = |attrs: &str, then: &str| {
        after(&format!(
            r##"{then}<redrawbox {attrs}><point x="-0.1" y="-1" z="-0.1" /><size x="0.6" y="2" z="0.3" /></redrawbox>"##
        ))
    };
    assert_eq!(redrawbox("", r#"<setmkbound mk="1" />"#), (45, 15, 133));
    assert_eq!(redrawbox(r#"mkfluid="1""#, r#"<setmkbound mk="1" />"#), (45, 27, 106));
    assert_eq!(redrawbox(r#"mkbound="0""#, r#"<setmkbound mk="1" />"#), (32, 13, 133));
    assert_eq!(redrawbox(r#"mkfluid="1""#, "<setmkvoid />"), (45, 0, 106));
    // GenCase 4 draws the same particles with setmkback* as without (measured): a warning.
    let back = format!(
        r##"{filled}<setmkbackfluid mk="1" /><setmkbound mk="1" /><drawbox><boxfill>solid</boxfill><point x="-0.1" y="-1" z="-0.1" /><size x="0.6" y="2" z="0.3" /></drawbox>"##
    );
    let plain = back.replace(r#"<setmkbackfluid mk="1" />"#, "");
    let (a, b) = (scene(&case(&back)), scene(&case(&plain)));
    assert_eq!(a.particles.mk, b.particles.mk);
    assert!(
        a.warnings.iter().any(|w| w.contains("<setmkbackfluid> is ignored")),
        "{:?}",
        a.warnings
    );
    // A border kind surfzone cannot read is named.
    let e = err(&case(&format!(
        r##"{filled}<setmkbound mk="1" /><redrawnear targettp="liquid" bordertp="bound" />"##
    )));
    assert!(e.contains("targettp=\"liquid\": expected fluid, bound or void"), "{e}");
    // GenCase 5's <dirfilter> (surfzone's reading: GenCase 4 ignores it): `bottom` three times
    // thickens the bed downwards by three rows; `left` takes the nodes just left of a wall node.
    let dir = |filter: &str, times: u32| {
        after(&format!(
            r##"<setmkbound mk="1" /><redrawnear times="{times}" targettp="void" bordertp="bound"><dirfilter>{filter}</dirfilter></redrawnear>"##
        ))
        .1
    };
    assert_eq!(dir("bottom", 3), 63);
    assert_eq!(dir("left", 1), 13 + 5);
    assert_eq!(dir("all", 1), 65, "all: every neighbour, as without a filter");
    let e = err(&case(&format!(
        r##"{filled}<setmkbound mk="1" /><redrawnear targettp="void" bordertp="bound"><dirfilter>up</dirfilter></redrawnear>"##
    )));
    assert!(e.contains("'up': expected all, top, bottom"), "{e}");
}

/// A 2D case whose commands may read the survey `bed.xyz`.
fn with_points(commands: &str, xyz: &str) -> Result<Scene, String> {
    let files = |name: &str| -> Result<Vec<u8>, String> {
        if name == "bed.xyz" {
            Ok(xyz.as_bytes().to_vec())
        } else {
            Err(format!("no file {name}"))
        }
    };
    Scene::from_xml_with_files(&case(commands), "case.xml", &files).map_err(|e| e.to_string())
}

/// `drawbathymetry`: a survey of the bed z = 0.3 − 0.3 x² on a 0.1 m plan grid, moved up
/// 0.1 m, sampled at 0.05 m over x 0..1, widened by a line 0.3 m before x = 0 at z 0.45 and
/// moved down 0.05 m at the end. The 2D section must lie on that bed within the triangle rule's
/// 0.6 dp (normal to the bed: 0.7 dp vertically on its steepest slope, 0.6) and leave no
/// lattice column along it empty.
#[test]
fn a_bathymetry_from_surveyed_points_draws_its_bed() {
    let mut xyz = String::from("# x y z\n");
    for i in 0..=10 {
        for j in -5..=5 {
            let (x, y) = (i as f64 * 0.1, j as f64 * 0.1);
            xyz += &format!("{x} {y} {}\n", 0.3 - 0.3 * x * x);
        }
    }
    let cmds = r##"<setmkbound mk="3" /><drawbathymetry>
<zpoints file="bed.xyz"><move x="0" y="0" z="0.1" /><selection><point x="-1" y="-0.35" /><size x="3" y="0.7" /></selection></zpoints>
<grid dp="0.05"><initdomain><point x="0" y="-0.2" /><size x="1" y="0.4" /></initdomain>
<expands><xmin size="0.3" z="0.45" /></expands><finalmove x="0" y="0" z="-0.05" /></grid>
<savegrid file="true" /></drawbathymetry>"##;
    let s = with_points(cmds, &xyz).unwrap_or_else(|e| panic!("{e}"));
    let bed = |x: f64| {
        if x < 0.0 {
            0.35 + (0.40 - 0.35) * (-x / 0.3)
        } else {
            0.35 - 0.3 * x * x
        }
    };
    let dp = 0.05;
    let pts: Vec<glam::DVec3> = (0..s.particles.len())
        .filter(|&i| s.particles.mk[i] == 13)
        .map(|i| s.particles.pos[i])
        .collect();
    assert_eq!(pts.len(), s.n_boundary(), "the bed is the only boundary");
    for p in &pts {
        assert!(
            (-0.3 - 0.6 * dp..=1.0 + 0.6 * dp).contains(&p.x),
            "{p:?} beyond the bed's ends"
        );
        assert!(
            (p.z - bed(p.x)).abs() <= 0.71 * dp,
            "{p:?}: {:.4} from the bed",
            p.z - bed(p.x)
        );
    }
    for k in -6..=20 {
        let x = k as f64 * dp;
        assert!(pts.iter().any(|p| (p.x - x).abs() < 1e-9), "no bed particle at x = {x}");
    }
    // What surfzone does not read yet is named, and bad survey lines are placed.
    let e = with_points(&cmds.replace("bed.xyz", "bed.vtk"), &xyz).unwrap_err();
    assert!(e.contains("VTK") && e.contains("does not implement yet"), "{e}");
    let e = with_points(cmds, &xyz.replacen("0 0 0.3", "0 zero 0.3", 1)).unwrap_err();
    assert!(e.contains("line") && e.contains("expected three numbers"), "{e}");
    let e = with_points(&cmds.replace(r#"<grid dp="0.05">"#, r#"<grid file="g.vtk">"#), &xyz).unwrap_err();
    assert!(e.contains("<grid file>"), "{e}");
    let e = with_points(
        &cmds.replace(r#"<size x="3" y="0.7" />"#, r#"<size x="0.05" y="0.05" />"#),
        &xyz,
    )
    .unwrap_err();
    assert!(e.contains("left after the selection"), "{e}");
}

/// `<layers>` on `drawextrude`: the tank's outline (down the left wall, along the bed, up the
/// right wall) extruded along +y is drawn again 1 and 2 dp away from the water by layers −1 and
/// −2 (positive layers lie to the left of the outline's direction seen with the extrusion
/// pointing away, towards the water here, as DualSPHysics's `GenericWaveTank` shows: its bed's
/// `vdp="0*,-1,-2,-3"` gives its processed copy's counts to a node), its corners mitred: each
/// copy's walls are k dp longer downwards and its bed 2k dp longer, so the three outlines hold
/// 45, 49 and 53 nodes, each on its offset line.
#[test]
fn extrude_layers_thicken_the_outline_away_from_the_water() {
    let outline = |layers: &str| {
        format!(
            r##"<setdrawmode mode="face" /><setmkbound mk="0" /><drawextrude closed="false">
<point x="0" y="-1" z="0.6" /><point x="0" y="-1" z="0" /><point x="1" y="-1" z="0" /><point x="1" y="-1" z="0.6" />
<extrude x="0" y="2" z="0" />{layers}</drawextrude>"##
        )
    };
    assert_eq!(bound_count(&outline("")), 45);
    let s = scene(&case(&outline(r#"<layers vdp="0,-1,-2" />"#)));
    assert_eq!(s.n_boundary(), 45 + 49 + 53);
    let dp = 0.05;
    for i in 0..s.particles.len() {
        if s.particles.mk[i] != 10 {
            continue;
        }
        let p = s.particles.pos[i];
        // Layer k lies on x = −k dp, z = −k dp or x = 1 + k dp, for k in 0..=2, never inside.
        let k_left = -p.x / dp;
        let k_bed = -p.z / dp;
        let k_right = (p.x - 1.0) / dp;
        let on = |k: f64, other: f64| {
            (k - k.round()).abs() < 1e-6 && (0.0..=2.0).contains(&k.round()) && other >= -k.round() * dp - 1e-9
        };
        assert!(
            ((on(k_left, p.z) || on(k_right, p.z)) && p.z <= 0.6 + 1e-9) || on(k_bed, p.x.min(1.0 - p.x)),
            "{p:?} is on no layer"
        );
    }
}

/// `<modefill>` beyond `void`: the flood passes through the kinds listed (`mkfluid`/`mkbound`
/// narrowing them), counts as GenCase 4 gives on the tank filled with fluid mk 1 (mk 2).
#[test]
fn fills_through_the_kinds_modefill_names_equal_gencase4() {
    let filled = format!(
        r##"{TANK}<setmkfluid mk="1" /><fillbox x="0.5" y="0" z="0.3"><modefill>void</modefill><point x="0" y="-1" z="0" /><size x="1" y="2" z="0.4" /></fillbox>"##
    );
    let after = |then: &str| {
        let s = scene(&case(&format!("{filled}{then}")));
        [10, 12, 2, 3].map(|mk| count_mk(&s, mk))
    };
    let point = |mk: &str, attrs: &str, at: (f64, f64), mode: &str| {
        after(&format!(
            r##"<{mk} mk="2" /><fillpoint x="{}" y="0" z="{}" {attrs}><modefill>{mode}</modefill></fillpoint>"##,
            at.0, at.1
        ))
    };
    assert_eq!(
        point("setmkfluid", r#"mkfluid="1""#, (0.5, 0.2), "fluid"),
        [45, 0, 0, 133]
    );
    assert_eq!(
        point("setmkfluid", r#"mkfluid="3""#, (0.5, 0.2), "fluid"),
        [45, 0, 133, 0]
    );
    assert_eq!(
        point("setmkbound", r#"mkbound="0""#, (0.0, 0.2), "bound"),
        [0, 45, 133, 0]
    );
    assert_eq!(
        point("setmkfluid", r#"mkfluid="1""#, (0.5, 0.5), "void | fluid"),
        [45, 0, 0, 1954]
    );
    assert_eq!(point("setmkfluid", "", (0.5, 0.2), "fluid | bound"), [0, 0, 0, 178]);
    assert_eq!(
        after(
            r##"<setmkfluid mk="2" /><fillbox x="0.2" y="0" z="0.2"><modefill>fluid | bound</modefill><point x="-0.1" y="-1" z="-0.1" /><size x="0.6" y="2" z="0.5" /></fillbox>"##
        ),
        [28, 0, 70, 80]
    );
    let e = err(&case(&format!(
        r##"{filled}<setmkbound mk="2" /><fillpoint x="0.5" y="0" z="0.2"><modefill>border</modefill></fillpoint>"##
    )));
    assert!(e.contains("'border'") && e.contains("does not implement yet"), "{e}");
}

/// `fillprism` and `fillfigure`: the flood kept strictly behind the faces' planes and within the
/// points' box; counts GenCase 4 gives on the same commands (fluid mk 1, output mk 2).
#[test]
fn prism_and_figure_fills_equal_gencase4() {
    let prism = |outline: &[(f64, f64)], seed: (f64, f64), mode: &str, before: &str| {
        let side = |y: f64| -> String {
            outline
                .iter()
                .map(|(x, z)| format!(r#"<point x="{x}" y="{y}" z="{z}" />"#))
                .collect()
        };
        let s = scene(&case(&format!(
            r#"{before}<setmkfluid mk="1" /><fillprism x="{}" y="0" z="{}">{}{}<modefill>{mode}</modefill></fillprism>"#,
            seed.0,
            seed.1,
            side(-1.0),
            side(1.0)
        )));
        (count_mk(&s, 2), count_mk(&s, 10))
    };
    let rect = [(0.0, 0.0), (0.0, 0.5), (1.0, 0.5), (1.0, 0.0)];
    assert_eq!(prism(&rect, (0.5, 0.25), "void", ""), (171, 0));
    let turned: Vec<(f64, f64)> = rect.iter().rev().copied().collect();
    assert_eq!(
        prism(&turned, (0.5, 0.25), "void", ""),
        (0, 0),
        "given the other way round: no inside"
    );
    assert_eq!(
        prism(&[(0.0, 0.0), (0.0, 0.5), (1.0, 0.0)], (0.2, 0.1), "void", ""),
        (81, 0)
    );
    let ell = [(0.0, 0.0), (0.0, 0.5), (0.3, 0.5), (0.3, 0.2), (1.0, 0.2), (1.0, 0.0)];
    assert_eq!(
        prism(&ell, (0.1, 0.1), "void", ""),
        (15, 0),
        "the planes' intersection, as GenCase 4"
    );
    let wide = [(-0.2, -0.2), (-0.2, 0.5), (1.2, 0.5), (1.2, -0.2)];
    assert_eq!(prism(&wide, (0.5, 0.25), "void", TANK), (171, 45));
    assert_eq!(prism(&wide, (0.5, 0.25), "void | bound", TANK), (351, 6));
    // The same box as a figure of 12 triangles (x 0..1, y −1..1, z 0..0.5), normals outward.
    let corner = |i: usize| (i & 1, (i >> 1) & 1, (i >> 2) & 1);
    let pts: String = (0..8)
        .map(|i| {
            let (x, y, z) = corner(i);
            format!(r#"<point x="{x}" y="{}" z="{}" />"#, 2 * y as i64 - 1, 0.5 * z as f64)
        })
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
    ];
    let figure = |faces: &[[usize; 4]], reverse: bool| {
        let tris: String = faces
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .map(|t| if reverse { [t[0], t[2], t[1]] } else { t })
            .map(|t| format!(r#"<triangle x="{}" y="{}" z="{}" />"#, t[0], t[1], t[2]))
            .collect();
        let s = scene(&case(&format!(
            r#"<setmkfluid mk="1" /><fillfigure x="0.5" y="0" z="0.25"><points>{pts}</points><triangles>{tris}</triangles><modefill>void</modefill></fillfigure>"#
        )));
        count_mk(&s, 2)
    };
    assert_eq!(figure(&quads, false), 171);
    assert_eq!(figure(&quads, true), 0);
    assert_eq!(
        figure(&quads[..3], false),
        180,
        "three faces and the points' box bound it"
    );
}

/// `drawwave`: GenCase 4's solitary-wave block, counts equal GenCase 4's on the same commands
/// (its particles' columns follow z0 + depth + H sech²(k (x − x0)), k = √(3H/(4d³))).
#[test]
fn a_drawn_solitary_wave_equals_gencase4() {
    let wave = |z0: f64, p: (f64, f64), size: (f64, f64)| {
        let s = scene(&case(&format!(
            r#"<setmkfluid mk="1" /><drawwave depth="0.4" hmaxwave="0.3" x0="1" z0="{z0}"><point x="{}" y="-1" z="{}" /><size x="{}" y="2" z="{}" /></drawwave>"#,
            p.0, p.1, size.0, size.1
        )));
        count_mk(&s, 2)
    };
    assert_eq!(wave(0.0, (0.0, 0.0), (2.0, 1.0)), 461);
    assert_eq!(wave(0.1, (0.2, -0.2), (1.5, 1.2)), 564);
    assert_eq!(wave(0.1, (0.2, -0.2), (1.5, 0.6)), 403, "the box clips the crest");
}

/// `<periodicy>` on a bathymetry (surfzone's reading, docs/scenes.md): a bed tilted along y,
/// z = 0.3 + 0.5 y over y −0.1..0.3, meets itself across the ends; the lattice's plane y = 0 lies
/// within `flatwidth` of the low end, so the section lies at the two ends' mean height, 0.35, not
/// at the bed's own 0.3.
#[test]
fn a_periodic_bathymetry_meets_itself_across_its_ends() {
    let mut xyz = String::new();
    for i in 0..=10 {
        for j in -2..=4 {
            let (x, y) = (i as f64 * 0.1, j as f64 * 0.1);
            xyz += &format!("{x} {y} {}\n", 0.3 + 0.5 * y);
        }
    }
    let bed = |periodic: &str| {
        let cmds = format!(
            r##"<setmkbound mk="3" /><drawbathymetry><zpoints file="bed.xyz" /><grid dp="0.05"><initdomain><point x="0" y="-0.1" /><size x="1" y="0.4" /></initdomain>{periodic}</grid></drawbathymetry>"##
        );
        let s = with_points(&cmds, &xyz).unwrap_or_else(|e| panic!("{e}"));
        let z: Vec<f64> = (0..s.particles.len())
            .filter(|&i| s.particles.mk[i] == 13)
            .map(|i| s.particles.pos[i].z)
            .collect();
        z.iter().sum::<f64>() / z.len() as f64
    };
    let plain = bed("");
    let periodic = bed(r#"<periodicy rampwidth="0.1" flatwidth="0.15" />"#);
    assert!((plain - 0.30).abs() < 0.01, "plain bed at {plain}");
    assert!((periodic - 0.35).abs() < 0.01, "periodic bed at {periodic}");
}

#[test]
fn box_layers_thicken_the_walls_outward() {
    // DualSPHysics 5's <layers>: the box drawn again vdp·dp further out (GenCase 4 has none).
    let one = bound_count(TANK);
    let three = bound_count(&TANK.replace("<point x=\"0\"", "<layers vdp=\"0,1,2\" /><point x=\"0\""));
    // Each outer copy of the open box is longer by 2 dp along the bottom and by 2 dp (one below,
    // one above) up each side: 45, 51, 57 nodes.
    assert_eq!(one, 45);
    assert_eq!(three, 45 + (45 + 6) + (45 + 12));
}

#[test]
fn spheres_and_cylinders_hold_their_volume() {
    // Exact surfaces and interiors (GenCase 4 draws triangulated ones; docs/scenes.md): the
    // interior nodes of a solid disc of radius 0.5 at dp 0.05 number π r²/dp² within the
    // lattice's discreteness (one ring of nodes, 2π r/dp).
    let disc = r##"<setdrawmode mode="solid" /><setmkbound mk="0" /><drawcylinder radius="0.5"><point x="0.7" y="-1" z="0.6" /><point x="0.7" y="1" z="0.6" /></drawcylinder>"##;
    let n = bound_count(disc) as f64;
    let area = std::f64::consts::PI * 100.0;
    assert!((n - area).abs() < 2.0 * std::f64::consts::PI * 10.0, "{n} vs {area}");
    let ring = bound_count(&disc.replace("solid", "face").replace(
        r##"<drawcylinder radius="0.5""##,
        r##"<drawcylinder radius="0.5" mask="3""##,
    ));
    assert!(
        (ring as f64 - 2.0 * std::f64::consts::PI * 10.0).abs() < 15.0,
        "ring {ring}"
    );
    let sphere = r##"<setdrawmode mode="solid" /><setmkbound mk="0" /><drawsphere radius="0.5"><point x="0.7" y="0" z="0.6" /></drawsphere>"##;
    assert_eq!(bound_count(sphere), n as usize, "a sphere's y = 0 slice is the disc");
}

/// A 3D case at dp 0.1 over [-2, 3]³ (as the GenCase 4 runs), reading `mesh.stl` from `stl`.
fn scene_3d_with_mesh(commands: &str, stl: &str) -> Scene {
    scene_3d_with_file(commands, "mesh.stl", stl)
}

fn scene_3d_with_file(commands: &str, file: &str, content: &str) -> Scene {
    let xml = case(commands)
        .replace(
            r#"<pointmin x="-0.5" y="0" z="-0.5" />"#,
            r#"<pointmin x="-2" y="-2" z="-2" />"#,
        )
        .replace(
            r#"<pointmax x="2" y="0" z="1.5" />"#,
            r#"<pointmax x="3" y="3" z="3" />"#,
        )
        .replace(r#"<definition dp="0.05">"#, r#"<definition dp="0.1">"#);
    let files = |name: &str| -> Result<Vec<u8>, String> {
        if name == file {
            Ok(content.as_bytes().to_vec())
        } else {
            Err(format!("no file {name}"))
        }
    };
    match Scene::from_xml_with_files(&xml, "case.xml", &files) {
        Ok(s) => s,
        Err(e) => panic!("the scene should read:\n{e}"),
    }
}

fn ascii_stl(tris: &[[[f64; 3]; 3]]) -> String {
    let mut s = String::from("solid test\n");
    for t in tris {
        s += "facet normal 0 0 0\nouter loop\n";
        for v in t {
            s += &format!("vertex {} {} {}\n", v[0], v[1], v[2]);
        }
        s += "endloop\nendfacet\n";
    }
    s + "endsolid test\n"
}

/// The unit-half cube [0, 0.5]³ as 12 triangles.
fn cube_stl() -> String {
    let v = |i: usize| {
        [
            0.5 * (i & 1) as f64,
            0.5 * ((i >> 1) & 1) as f64,
            0.5 * ((i >> 2) & 1) as f64,
        ]
    };
    let quads = [
        [0, 2, 6, 4],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 3, 7, 6],
        [0, 1, 3, 2],
        [4, 5, 7, 6],
    ];
    let tris: Vec<[[f64; 3]; 3]> = quads
        .iter()
        .flat_map(|q| [[v(q[0]), v(q[1]), v(q[2])], [v(q[0]), v(q[2]), v(q[3])]])
        .collect();
    ascii_stl(&tris)
}

#[test]
fn stl_meshes_equal_gencase4() {
    // GenCase 4: a closed cube mesh draws its surface, 6³ − 4³ = 152 nodes, in every draw mode;
    // autofill (GenCase 5) adds the 4³ inside.
    for mode in ["full", "face", "solid"] {
        let s = scene_3d_with_mesh(
            &format!(r#"<setdrawmode mode="{mode}" /><setmkbound mk="0" /><drawfilestl file="mesh.stl" />"#),
            &cube_stl(),
        );
        assert_eq!(s.n_boundary(), 152, "mode {mode}");
    }
    let s = scene_3d_with_mesh(
        r#"<setmkbound mk="0" /><drawfilestl file="mesh.stl" autofill="true" />"#,
        &cube_stl(),
    );
    assert_eq!(s.n_boundary(), 216);
    // The mesh's own transform, then the current matrix (GenCase 4 puts a tiny triangle at
    // (0.6, 0.5, 0.2) on these nodes).
    let tiny = ascii_stl(&[[[0.6, 0.5, 0.2], [0.601, 0.5, 0.2], [0.6, 0.501, 0.2]]]);
    let at = |commands: &str| {
        let s = scene_3d_with_mesh(&format!(r#"<setmkbound mk="0" />{commands}"#), &tiny);
        let i = (0..s.particles.len())
            .find(|&i| !s.particles.kind[i].is_fluid())
            .expect("a node");
        let p = s.particles.pos[i];
        [p.x, p.y, p.z].map(|c| ((c + 2.0) / 0.1).round() as i64)
    };
    let file = |children: &str| format!(r#"<drawfilestl file="mesh.stl">{children}</drawfilestl>"#);
    assert_eq!(
        at(&file(
            r#"<drawrotate angx="0" angy="0" angz="30" /><drawscale x="2" y="1" z="3" />"#
        )),
        [28, 30, 26]
    );
    assert_eq!(
        at(&file(r#"<drawrotate angx="30" angy="0" angz="60" />"#)),
        [20, 27, 24]
    );
    assert_eq!(
        at(&file(
            r#"<drawmove x="0.1" y="0.2" z="0.3" /><drawrotate angx="0" angy="0" angz="30" />"#
        )),
        [24, 29, 25]
    );
    let global = format!(
        r#"<move x="0.1" y="0" z="0" /><rotate ang="30" x="0" y="0" z="1" />{}"#,
        file("")
    );
    assert_eq!(at(&global), [29, 21, 22]);
}

/// The cube of `cube_stl` as 8 vertices and 6 quadrilaterals, in ASCII PLY and legacy VTK.
fn cube_ply_and_vtk() -> (String, String) {
    let v: Vec<String> = (0..8)
        .map(|i| {
            format!(
                "{} {} {}\n",
                0.5 * (i & 1) as f64,
                0.5 * ((i >> 1) & 1) as f64,
                0.5 * ((i >> 2) & 1) as f64
            )
        })
        .collect();
    let quads = ["0 2 6 4", "1 3 7 5", "0 1 5 4", "2 3 7 6", "0 1 3 2", "4 5 7 6"];
    let faces: String = quads.iter().map(|q| format!("4 {q}\n")).collect();
    let ply = format!(
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n{}{faces}",
        v.concat()
    );
    let vtk = format!(
        "# vtk DataFile Version 3.0\ncube\nASCII\nDATASET POLYDATA\nPOINTS 8 float\n{}POLYGONS 6 30\n{faces}",
        v.concat()
    );
    (ply, vtk)
}

#[test]
fn ply_and_vtk_meshes_equal_gencase4() {
    // GenCase 4 on the same files: 152 nodes for either (the STL cube's), 164 for the PLY moved
    // and turned; a <polyselec> that leaves the quads out draws nothing.
    let (ply, vtk) = cube_ply_and_vtk();
    let ply_count = |children: &str| {
        scene_3d_with_file(
            &format!(r#"<setmkbound mk="0" /><drawfileply file="cube.ply">{children}</drawfileply>"#),
            "cube.ply",
            &ply,
        )
        .n_boundary()
    };
    assert_eq!(ply_count(""), 152);
    assert_eq!(
        ply_count(r#"<drawmove x="0.1" y="0.2" z="0.3" /><drawrotate angx="0" angy="0" angz="30" />"#),
        164
    );
    let vtk_count = |select: &str| {
        scene_3d_with_file(
            &format!(r#"<setmkbound mk="0" /><drawfilevtk file="cube.vtk">{select}</drawfilevtk>"#),
            "cube.vtk",
            &vtk,
        )
        .n_boundary()
    };
    assert_eq!(vtk_count(""), 152);
    assert_eq!(vtk_count("<polyselec>quads</polyselec>"), 152);
    assert_eq!(vtk_count("<polyselec>polygons</polyselec>"), 152);
    assert_eq!(vtk_count("<polyselec>triangles</polyselec>"), 0);
    let s = scene_3d_with_file(
        r#"<setmkbound mk="0" /><drawfileply file="cube.ply" autofill="true" />"#,
        "cube.ply",
        &ply,
    );
    assert_eq!(s.n_boundary(), 216);
    // A broken file is named with what is wrong in it.
    let files = |name: &str| -> Result<Vec<u8>, String> {
        match name {
            "bad.ply" => Ok(ply.replace("4 0 2 6 4", "4 0 2 6 44").into_bytes()),
            "bad.vtk" => Ok(b"# vtk DataFile Version 3.0\nx\nASCII\nDATASET STRUCTURED_POINTS\n".to_vec()),
            _ => Err(format!("no file {name}")),
        }
    };
    for (cmd, want) in [
        (r#"<drawfileply file="bad.ply" />"#, "vertex 44"),
        (r#"<drawfilevtk file="bad.vtk" />"#, "bad.vtk"),
    ] {
        let xml = case(&format!(r#"<setmkbound mk="0" />{cmd}"#));
        let e = Scene::from_xml_with_files(&xml, "case.xml", &files)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{e}");
    }
}

// ---- 7. Motions ----

/// The tank (mkbound 0) with `motion` for its mkbound 0, and `files` for the data it names.
fn moving_tank(motion: &str, files: &dyn Fn(&str) -> Result<Vec<u8>, String>) -> Scene {
    let xml = case(TANK)
        .replace(
            "</geometry>",
            &format!("</geometry>\n<motion><objreal ref=\"0\">{motion}</objreal></motion>"),
        )
        .replace(r#"key="TimeMax" value="0.1""#, r#"key="TimeMax" value="1""#);
    match Scene::from_xml_with_files(&xml, "case.xml", files) {
        Ok(s) => s,
        Err(e) => panic!("the scene should read:\n{e}"),
    }
}

fn no_files(name: &str) -> Result<Vec<u8>, String> {
    Err(format!("no file {name}"))
}

/// Each tank particle against `want(initial position, t)` after a CPU run to `t_end`, and the
/// GPU's against the CPU's within the f32 rounding of one step's motion a step.
fn check_motion(scene: &Scene, t_end: f64, want: impl Fn(glam::DVec3, f64) -> glam::DVec3) {
    use surfzone_engine::Backend;
    let mk = scene.mk_of_mkbound(0).expect("tank mk");
    let start: std::collections::HashMap<u32, glam::DVec3> = (0..scene.particles.len())
        .filter(|&i| scene.particles.mk[i] == mk)
        .map(|i| (scene.particles.idp[i], scene.particles.pos[i]))
        .collect();
    let mut c = surfzone_engine::Simulation::new(scene).expect("sim");
    c.advance(t_end).expect("cpu");
    let t = c.time();
    let pc = c.particles().clone();
    let mut moved = 0.0f64;
    for i in (0..pc.len()).filter(|&i| pc.mk[i] == mk) {
        let p0 = start[&pc.idp[i]];
        let w = want(p0, t);
        assert!(
            (pc.pos[i] - w).length() < 1e-9,
            "particle {} at {} not {w}",
            pc.idp[i],
            pc.pos[i]
        );
        moved = moved.max((w - p0).length());
    }
    assert!(moved > 1e-3, "the tank moves ({moved} m)");
    let Some(mut g) = surfzone_tests::gpu_or_skip(scene) else {
        return;
    };
    g.advance(t_end).expect("gpu");
    let pg = g.particles().expect("download").clone();
    let ig: std::collections::HashMap<u32, usize> = pg.idp.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let bound = 2.0 * c.steps() as f64 * f32::EPSILON as f64 * 1.5;
    for i in (0..pc.len()).filter(|&i| pc.mk[i] == mk) {
        let d = (pc.pos[i] - pg.pos[ig[&pc.idp[i]]]).length();
        assert!(
            d <= bound,
            "GPU particle {} {d:.2e} m from the CPU's (bound {bound:.1e})",
            pc.idp[i]
        );
    }
}

/// DualSPHysics's sense: a positive angle turns clockwise seen from axisp2.
fn turned(p: glam::DVec3, centre: glam::DVec3, theta: f64) -> glam::DVec3 {
    let r = p - centre;
    let (s, c) = theta.sin_cos();
    centre + glam::DVec3::new(r.x * c - r.z * s, r.y, r.x * s + r.z * c)
}

#[test]
fn a_tank_rocks_as_its_rotational_sinusoid_says_on_both_backends() {
    // The sloshing tank's motion (SPHERIC benchmark 10 rocks its tank this way), 4° at 1 Hz.
    let motion = r##"<begin mov="1" start="0" />
<mvrotsinu id="1" duration="10" anglesunits="degrees"><freq v="1" /><ampl v="4" /><phase v="0" />
<axisp1 x="0.5" y="-1" z="0" /><axisp2 x="0.5" y="1" z="0" /></mvrotsinu>"##;
    let scene = moving_tank(motion, &no_files);
    let centre = glam::DVec3::new(0.5, 0.0, 0.0);
    let amp = 4f64.to_radians();
    check_motion(&scene, 0.1, |p, t| {
        turned(p, centre, amp * (std::f64::consts::TAU * t).sin())
    });
}

#[test]
fn rotation_files_and_position_files_drive_bodies() {
    // mvrotfile: angles in degrees against time; mvfile: x and z against time (column 2 unused).
    let files = |name: &str| -> Result<Vec<u8>, String> {
        match name {
            "angles.dat" => Ok(b"0 0\n0.05 1.5\n0.2 3\n".to_vec()),
            "path.csv" => Ok(b"time;x;unused;z\n0;0;9;0\n0.1;0.02;9;0.01\n0.3;0.05;9;0.01\n".to_vec()),
            _ => Err(format!("no file {name}")),
        }
    };
    let rot = r##"<begin mov="1" start="0" />
<mvrotfile id="1" duration="10" anglesunits="degrees"><file name="angles.dat" />
<axisp1 x="0" y="-1" z="0" /><axisp2 x="0" y="1" z="0" /></mvrotfile>"##;
    let scene = moving_tank(rot, &files);
    let angle = |t: f64| {
        if t <= 0.05 {
            1.5 * t / 0.05
        } else {
            1.5 + 1.5 * (t - 0.05) / 0.15
        }
    };
    check_motion(&scene, 0.08, |p, t| turned(p, glam::DVec3::ZERO, angle(t).to_radians()));
    let path = r##"<begin mov="1" start="0" />
<mvfile id="1" duration="10"><file name="path.csv" fields="4" fieldtime="0" fieldx="1" fieldz="3" /></mvfile>"##;
    let scene = moving_tank(path, &files);
    check_motion(&scene, 0.15, |p, t| {
        let d = if t <= 0.1 {
            glam::DVec3::new(0.02, 0.0, 0.01) * (t / 0.1)
        } else {
            glam::DVec3::new(0.02 + 0.03 * (t - 0.1) / 0.2, 0.0, 0.01)
        };
        p + d
    });
}

#[test]
fn a_misspelt_note_is_still_a_note() {
    let xml = surfzone_tests::small_dam_break(0.1, "").replace(
        "<rhop0 value=\"1000\" />",
        "<rhop0 value=\"1000\" unit_comment=\"kg/m^3\" />",
    );
    assert!(Scene::from_xml(&xml, "case.xml").is_ok());
}

// ---- 8. Initial conditions ----

const BLOCK: &str = r##"<setdrawmode mode="full" /><setmkfluid mk="1" /><drawbox><boxfill>solid</boxfill><point x="0" y="-1" z="0" /><size x="0.5" y="2" z="0.5" /></drawbox>"##;

#[test]
fn initial_velocities_follow_their_profiles() {
    let with = |initials: &str, execution: &str| {
        scene(
            &case_with(BLOCK, execution).replace("</geometry>", &format!("</geometry><initials>{initials}</initials>")),
        )
    };
    // Linear from 1 m/s at z = 0 to 3 m/s at z = 0.5, along x, only for x <= 0.2.
    let s = with(
        r##"<velocity mkfluid="1"><direction x="2" y="0" z="0" /><velocity2 v="1" z="0" v2="3" z2="0.5" />
<onlypos><posmax x="0.2" /></onlypos></velocity><densitydepth mkfluid="1" />"##,
        "",
    );
    let mut n = 0;
    for i in (0..s.particles.len()).filter(|&i| s.particles.mk[i] == 2) {
        let (p, v) = (s.particles.pos[i], s.particles.vel[i]);
        let want = if p.x <= 0.2 { 1.0 + 4.0 * p.z } else { 0.0 };
        assert!((v.x as f64 - want).abs() < 1e-6 && v.z == 0.0, "{p}: {v}");
        n += usize::from(p.x <= 0.2);
    }
    assert!(n > 10);
    // The parabola through three points, from <special><initialize>.
    let s = with(
        "",
        r##"<special><initialize><fluidvelocity mkfluid="1"><direction x="0" y="0" z="1" />
<velocity3 v="0" z="0" v2="1" z2="0.25" v3="0" z3="0.5" /></fluidvelocity></initialize></special>"##,
    );
    for i in (0..s.particles.len()).filter(|&i| s.particles.mk[i] == 2) {
        let z = s.particles.pos[i].z;
        let want = 16.0 * z * (0.5 - z);
        assert!((s.particles.vel[i].z as f64 - want).abs() < 1e-6);
    }
    // Moving and turning a mk's particles: a quarter turn about y through the block's corner.
    let s = with(
        r##"<move mkfluid="1" x="0.1" y="0" z="0" /><rotateaxis mkfluid="1" angle="90" anglesunits="degrees">
<axisp1 x="0.1" y="0" z="0" /><axisp2 x="0.1" y="1" z="0" /></rotateaxis>"##,
        "",
    );
    let zs: Vec<f64> = (0..s.particles.len())
        .filter(|&i| s.particles.mk[i] == 2)
        .map(|i| s.particles.pos[i].z)
        .collect();
    assert!(zs.iter().all(|z| *z <= 1e-9), "turned below the axis: {:?}", &zs[..3]);
}

/// Settings DualSPHysics's inlet/outlet examples carry: `coefsound` 0 beside an explicit
/// `speedsound`, and `VerletSteps` 0 under Symplectic; both read as DualSPHysics reads them.
/// `coefsound` 0 with an automatic speedsound would make c0 = 0, and is refused.
#[test]
fn zero_coefsound_and_verletsteps_are_read_as_dualsphysics_reads_them() {
    let base = case(TANK);
    let explicit = base
        .replace(r#"<coefsound value="20" />"#, r#"<coefsound value="0" />"#)
        .replace(r#"<speedsound value="0" auto="true" />"#, r#"<speedsound value="15" auto="false" />"#)
        .replace(
            r#"<parameter key="TimeMax" value="0.1" />"#,
            r#"<parameter key="StepAlgorithm" value="2" /><parameter key="VerletSteps" value="0" /><parameter key="TimeMax" value="0.1" />"#,
        );
    assert_ne!(explicit, base);
    let s = scene(&explicit);
    assert!((s.c0 - 15.0).abs() < 1e-12, "c0 {}", s.c0);
    let auto = base.replace(r#"<coefsound value="20" />"#, r#"<coefsound value="0" />"#);
    let e = err(&auto);
    assert!(e.contains("<coefsound> is 0 and <speedsound> automatic"), "{e}");
}
