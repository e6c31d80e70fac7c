"""The paper's published numbers (multiscope-rss2023.tex), copied as data with the table each comes from.

Each row: tool trans mean, std (cm); tool rot mean, std (deg); probe trans mean, std (cm); probe rot mean, std
(deg); task success (0-1, None where the paper gives none).
"""

from __future__ import annotations

Row = tuple[float, float, float, float, float, float, float, float, float | None]

# Table III ("Results of MultiSCOPE with different tools over 10 trials"); wrench task success: Sec. VI-A2, 8 of 10
TABLE_III: dict[str, Row] = {
    "wrench": (0.47, 0.27, -0.76, 2.01, 0.49, 0.28, -2.67, 4.76, 0.8),
    "hex_key": (0.31, 0.16, 0.00, 3.03, 0.30, 0.18, 2.29, 3.60, None),
    "pawl": (0.33, 0.22, 2.23, 4.25, 0.63, 0.57, -2.48, 10.96, None),
    "gear": (0.49, 0.40, -2.66, 2.49, 1.10, 0.57, -3.48, 12.34, None),
}
# Table I ("ablation study across loss metrics ... over 5 trials")
TABLE_I: dict[str, Row] = {
    "L_P": (1.32, 0.74, 6.55, 18.26, 0.89, 0.35, 3.67, 26.77, 0.0),
    "L_C": (0.80, 0.31, -0.21, 2.60, 0.74, 0.40, 2.63, 5.30, 0.4),
    "L_F": (1.19, 0.59, -2.95, 3.26, 1.29, 0.70, -7.29, 14.68, 0.4),
    "L_Gamma": (0.46, 0.27, -1.26, 2.10, 1.06, 0.64, -5.36, 14.83, 0.8),
    "L_M": (1.30, 0.41, -1.98, 2.47, 1.65, 0.66, -6.06, 20.64, 0.2),
    "L_P,L_C,L_F": (0.66, 0.37, -2.13, 2.64, 0.82, 0.44, 0.08, 11.63, None),
    "L_P,L_C,L_F,L_Gamma": (0.61, 0.31, -0.47, 2.92, 0.84, 0.47, 2.45, 11.64, None),
    "L_P,L_C,L_F,L_M": (0.51, 0.31, -1.15, 2.79, 0.78, 0.49, -0.07, 11.80, None),
    "full": (0.48, 0.16, -0.50, 1.63, 0.50, 0.25, -1.71, 4.23, 1.0),
}
# Table II ("ablation study across standalone actions over 10 trials")
TABLE_II: dict[str, Row] = {
    "1": (1.15, 0.48, -3.71, 3.62, 0.51, 0.27, -2.36, 5.58, 0.2),
    "2": (1.72, 1.11, -0.23, 2.46, 0.58, 0.23, -1.79, 5.59, 0.1),
    "3": (0.84, 0.33, -2.25, 2.94, 0.6, 0.36, -0.71, 6.99, 0.7),
    "4": (0.88, 0.71, -2.27, 2.67, 0.94, 0.42, 2.77, 9.28, 0.5),
    "5": (0.83, 0.46, -0.86, 2.56, 0.75, 0.30, 3.51, 10.93, 0.5),
}
# Sec. VI-A3 (5 trials each): 5 % noise, 4 of 5 tasks; 8 %, none
NOISE: dict[str, Row] = {
    "5": (0.52, 0.31, -0.1, 3.08, 0.58, 0.48, 0.76, 5.38, 0.8),
    "8": (1.13, 0.33, 0.87, 1.27, 0.94, 0.62, -1.31, 5.09, 0.0),
}
