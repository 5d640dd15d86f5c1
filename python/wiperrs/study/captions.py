"""One line per figure of the demo's report: what it shows and what to look for."""

from __future__ import annotations

CAPTIONS = {
    "fig06_contact_by_curvature.png":
        "lip pressure along the blade on the three screen curvatures: the more curved the "
        "screen, the more pressure under the connector and the less at heel and tip "
        "(finding 1)",
    "fig07_contact_by_load.png":
        "lip pressure at the three arm loads: a heavier load raises the pressure under the "
        "connector, a lighter one leaves heel and tip carrying more (finding 4)",
    "fig08_load_vs_curvature.png":
        "per unit load, a load change against a curvature change: the two are not "
        "equivalent, and where along the blade they differ (finding 4)",
    "fig09_contact_by_attachment.png":
        "pressure with the attachment towards the heel or the tip: the peak follows the "
        "connector (bars: each case's connector)",
    "fig10_displacement_by_curvature.png":
        "heel, centre and tip displacement after the speed step, whole run and first "
        "periods: how long the start-up lasts and where the lip keeps moving",
    "fig11_amplitude_along_blade.png":
        "peak-to-peak displacement after the start-up along the blade, by curvature: where "
        "the blade vibrates most",
    "fig12a_spectrum_by_curvature.png":
        "whole-blade spectra by curvature: the peak frequency, and whether the curvature "
        "moves it",
    "fig12b_uniform_load.png":
        "the contact distribution against a uniform load and a uniform friction force: "
        "whether the distribution's shape changes the spectrum",
    "fig13_single_node_vs_chain.png":
        "one mass-spring-damper against the chain's centre node: where the single-node model "
        "of the paper suffices",
    "fig14_asymmetric_loading.png":
        "attachment towards heel or tip: spectra and amplitude along the blade",
    "fig15_contact_through_arc.png":
        "lip pressure over the blade and the wipe angle: how the contact changes through the "
        "stroke",
    "fig16_wipe_cycle_spectrogram.png":
        "whole wipe cycles: the lip's travel against the flip-over limit, and its spectrogram "
        "with the reversals marked",
    "fig17_uniform_friction_design_aim.png":
        "the paper's design aim simulated: pressure, friction force and vibration for the "
        "contact distribution, a uniform load and a uniform friction force",
    "fig18_robustness.png":
        "which finding holds on the reference and on each variant (blue holds, orange not)",
    "fig19_where_findings_hold.png":
        "where each finding holds as the lip foundation and the wiping speed move",
    "fig20_stability_modes.png":
        "growth rates of the rightmost modes of steady sliding: above zero, chatter sets in",
    "fig20b_unstable_mode_shapes.png":
        "the least stable modes' shapes along the blade: where chatter starts",
    "fig21_stability_map.png":
        "growth rate over speed and load, with the neutral curve (the onset of stick-slip)",
    "fig22_stability_through_wipe.png":
        "growth rate at each wipe angle of both strokes: chatter near the reversals",
    "fig23_optimised_blade.png":
        "the blade optimised for uniform friction through the wipe against the reference",
    "fig24_two_layer_modes.png":
        "the blade in motion: its body modes and the lip tip's frequency",
    "fig25_two_layer_spectra.png":
        "speed-step spectra of the blade in motion beside the paper's chain",
}
