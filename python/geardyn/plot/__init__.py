"""Figures, by concern: `trajectory` (waveform, phase portrait), `analysis` (the
four-panel figure of an analysis), `sweep` (bifurcation, waterfall, classification
map) and `style` (colours, labels and units shared by all of them)."""
