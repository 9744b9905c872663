//! Scene files: every element and attribute is supported or reported with file, line and name;
//! DualSPHysics's disabled items and cosmetic attributes are accepted.

use surfzone_engine::Scene;

fn base() -> String {
    surfzone_tests::small_dam_break(0.1, "")
}

fn err(xml: &str) -> String {
    match Scene::from_xml(xml, "case.xml") {
        Ok(_) => panic!("the scene should be refused"),
        Err(e) => e.to_string(),
    }
}

/// The line (1-based) of the first occurrence of `needle` in `xml`.
fn line_of(xml: &str, needle: &str) -> usize {
    xml[..xml.find(needle).expect("needle")].lines().count()
        + usize::from(xml[..xml.find(needle).expect("needle")].ends_with('\n'))
}

#[test]
fn the_bundled_style_scene_reads() {
    let s = Scene::from_xml(&base(), "case.xml").expect("scene");
    // Column 0.2 × 0.4 m at dp 0.01 drawn full, then walls over its bottom row and left column.
    assert_eq!(s.n_fluid(), 20 * 40);
    assert!(!s.three_d);
}

#[test]
fn malformed_xml_names_file_and_line() {
    let xml = base().replace("<rhop0 value=\"1000\" />", "<rhop0 value=\"1000\" >");
    let e = err(&xml);
    assert!(e.starts_with("case.xml:") && e.contains("malformed XML"), "{e}");
}

#[test]
fn unknown_element_is_an_error_with_its_line() {
    let xml = base().replace(
        "<setdrawmode mode=\"full\" />",
        "<setdrawmode mode=\"full\" />\n<drawboxx radius=\"1\" />",
    );
    let e = err(&xml);
    let line = line_of(&xml, "<drawboxx");
    assert!(e.starts_with(&format!("case.xml:{line}:")), "{e}");
    assert!(
        e.contains("<drawboxx> is not supported inside <mainlist> (did you mean <drawbox>?)"),
        "{e}"
    );
}

#[test]
fn unknown_attribute_is_an_error_with_a_suggestion() {
    let xml = base().replace("<gravity x=\"0\"", "<gravity xx=\"0\" x=\"0\"");
    let e = err(&xml);
    assert!(
        e.contains("unknown attribute 'xx'") && e.contains("did you mean 'x'"),
        "{e}"
    );
}

#[test]
fn parameter_typo_names_the_closest_key() {
    let xml = base().replace("key=\"Visco\"", "key=\"Vsico\"");
    let e = err(&xml);
    let line = line_of(&xml, "Vsico");
    assert!(e.starts_with(&format!("case.xml:{line}:")), "{e}");
    assert!(
        e.contains("unknown parameter key 'Vsico'") && e.contains("did you mean Visco?"),
        "{e}"
    );
}

#[test]
fn parameters_that_switch_on_unimplemented_features_are_errors() {
    let on = base().replace(
        "<parameter key=\"CoefDtMin\"",
        "<parameter key=\"ShiftAdvALE\" value=\"1\" />\n<parameter key=\"CoefDtMin\"",
    );
    assert!(err(&on).contains("ShiftAdvALE=1 switches on ALE advanced shifting"));
    let sps = base().replace(
        "key=\"ViscoTreatment\" value=\"1\"",
        "key=\"ViscoTreatment\" value=\"2\"",
    );
    assert!(err(&sps).contains("SPS"));
    let periodic = base().replace(
        "<parameter key=\"CoefDtMin\"",
        "<parameter key=\"XPeriodicIncZ\" value=\"0.3\" />\n<parameter key=\"CoefDtMin\"",
    );
    let e = err(&periodic);
    assert!(e.contains("XPeriodicIncZ") && e.contains("not implement"), "{e}");
    let chrono = base().replace("<special>", "<special>\n<chrono />");
    assert!(err(&chrono).contains("<special><chrono> is a DualSPHysics feature surfzone does not implement yet"));
    let relax = base().replace(
        "<special>",
        "<special>\n<relaxationzones><rzwaves_external_1d /></relaxationzones>",
    );
    assert!(err(&relax).contains("not implement"));
}

/// Particle shifting's keys are read, and values outside their rules are refused by name.
#[test]
fn shifting_parameters_are_read_and_checked() {
    let with = |extra: &str| {
        base().replace(
            "<parameter key=\"CoefDtMin\"",
            &format!("{extra}\n<parameter key=\"CoefDtMin\""),
        )
    };
    let ok = with(
        "<parameter key=\"Shifting\" value=\"2\" />\n<parameter key=\"ShiftCoef\" value=\"-3\" />\n<parameter key=\"ShiftTFS\" value=\"1.5\" />",
    );
    let scene = Scene::from_xml(&ok, "case.xml").expect("scene");
    assert_eq!(scene.params.shifting, surfzone_engine::scene::params::Shifting::NoFixed);
    assert_eq!((scene.params.shift_coef, scene.params.shift_tfs), (-3.0, 1.5));
    let e = err(&with("<parameter key=\"Shifting\" value=\"4\" />"));
    assert!(e.contains("parameter Shifting: value 4 is not one of"), "{e}");
    let e = err(&with("<parameter key=\"ShiftCoef\" value=\"2\" />"));
    assert!(e.contains("ShiftCoef must be < 0"), "{e}");
    // DualSPHysics never range-checks ShiftTFS: a value at or above the dimension is a warning.
    let s = Scene::from_xml(&with("<parameter key=\"ShiftTFS\" value=\"2\" />"), "case.xml").expect("scene");
    assert!(
        s.warnings.iter().any(|w| w.contains("ShiftTFS 2 is not below 2")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn features_left_off_disabled_items_and_cosmetics_are_accepted() {
    let xml = base()
        .replace(
            "<parameter key=\"CoefDtMin\"",
            "<parameter key=\"Shifting\" value=\"0\" comment=\"off\" />\n\
             <parameter key=\"RigidAlgorithm\" value=\"1\" />\n\
             <parameter key=\"#Vsico\" value=\"oops\" />\n\
             <parameter key=\"DtFixedFile\" value=\"NONE\" />\n\
             <parameter key=\"Visco\" value=\"5\" active=\"false\" />\n\
             <parameter key=\"CoefDtMin\"",
        )
        .replace(
            "<rhop0 value=\"1000\" />",
            "<rhop0 value=\"1000\" comment=\"Reference density\" units_comment=\"kg/m^3\" />\n<_hdp value=\"2\" />",
        )
        .replace(
            "<setdrawmode mode=\"full\" />",
            "<setdrawmode mode=\"full\" />\n<_drawsphere radius=\"1\" />",
        );
    let s = Scene::from_xml(&xml, "case.xml").expect("accepted");
    assert_eq!(s.params.visco, 0.01, "a disabled parameter must not apply");
}

#[test]
fn bad_values_are_errors_not_defaults() {
    assert!(
        err(&base().replace("key=\"TimeMax\" value=\"0.1\"", "key=\"TimeMax\" value=\"abc\""))
            .contains("not a finite number")
    );
    assert!(err(&base().replace("<definition dp=\"0.01\">", "<definition dp=\"-0.01\">")).contains("dp must be > 0"));
    assert!(err(&base().replace("<setmkfluid mk=\"0\" />", "<setmkfluid mk=\"12\" />")).contains("outside 0..8"));
    assert!(err(&base().replace("<boxfill>solid</boxfill>", "<boxfill>sold</boxfill>")).contains("'sold'"));
}

/// DualSPHysics's `mkconfig` numbering: fluid mk = mkfluid + 1, boundary mk = mkbound +
/// fluidcount + 1 (GenCase 4 writes mkboundfirst = fluidcount + 1).
#[test]
fn mk_numbering_follows_mkconfig() {
    let s = Scene::from_xml(&base(), "case.xml").expect("scene");
    let fluid_mk: Vec<u16> = (0..s.particles.len())
        .filter(|&i| s.particles.kind[i].is_fluid())
        .map(|i| s.particles.mk[i])
        .collect();
    assert!(fluid_mk.iter().all(|&m| m == 1));
    assert!(
        s.particles
            .mk
            .iter()
            .zip(&s.particles.kind)
            .filter(|(_, k)| !k.is_fluid())
            .all(|(m, _)| *m == 10)
    );
    // Boundary particles come first, then fluid, as in DualSPHysics; ids in that order.
    let first_fluid = s.particles.kind.iter().position(|k| k.is_fluid()).expect("fluid");
    assert!(s.particles.kind[first_fluid..].iter().all(|k| k.is_fluid()));
    assert!(s.particles.idp.iter().enumerate().all(|(i, &id)| id as usize == i));
}

/// `<execution><surfzone><backend>` names the backend (and adapter) a scene runs on; a value
/// outside cpu|gpu, an adapter for the CPU and an unknown child are errors with their line.
#[test]
fn scene_may_name_its_backend() {
    let with = |inner: &str| base().replace("<execution>", &format!("<execution>\n<surfzone>{inner}</surfzone>"));
    assert_eq!(Scene::from_xml(&base(), "case.xml").expect("scene").backend, None);
    let s = Scene::from_xml(&with(r#"<backend value="gpu" adapter="llvmpipe" />"#), "case.xml").expect("scene");
    let b = s.backend.expect("backend");
    assert_eq!((b.name.as_str(), b.adapter.as_deref()), ("gpu", Some("llvmpipe")));
    let xml = with(r#"<backend value="cuda" />"#);
    let e = err(&xml);
    assert!(
        e.starts_with(&format!("case.xml:{}:", line_of(&xml, "<backend"))),
        "{e}"
    );
    assert!(e.contains("'cuda' is not one of cpu, gpu"), "{e}");
    assert!(err(&with(r#"<backend value="cpu" adapter="0" />"#)).contains("gpu backend only"));
    assert!(err(&with(r#"<threads value="2" />"#)).contains("<threads>"));
}
