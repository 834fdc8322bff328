"""IACS Polar Class (UR I2) rule-load request and result (issue 7; core.rules.iacs_ur_i2)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from app.schemas.common import Out, Strict
from app.schemas.headon import ShipSpec

PolarClass = Literal["PC1", "PC2", "PC3", "PC4", "PC5", "PC6", "PC7"]


class BowGeometry(Strict):
    """Bow form for I2.13.2: a wedge bow needs only the head-on ship's angles; a blunt bow e_b, B, L_B."""

    form: Literal["wedge", "blunt"] = "wedge"
    bow_shape_exponent: float | None = Field(None, gt=0, le=1, description="e_b of the waterline y = (B/2)(x/L_B)^e_b")
    bow_breadth_m: float | None = Field(None, gt=0, le=200, description="B, moulded breadth [m]")
    bow_length_m: float | None = Field(None, gt=0, le=200, description="L_B, where the waterline reaches B/2 [m]")

    @model_validator(mode="after")
    def _blunt(self):
        if self.form == "blunt" and None in (self.bow_shape_exponent, self.bow_breadth_m, self.bow_length_m):
            raise ValueError("a blunt bow needs bow_shape_exponent, bow_breadth_m and bow_length_m")
        return self


class BowAreaStation(Strict):
    """A station of the bow area given by the user: its position and hull angles at the UIWL."""

    x_from_fp_m: float = Field(ge=0, le=500, description="distance of the station aft of the forward perpendicular [m]")
    waterline_angle_deg: float | None = Field(None, gt=0, le=90, description="alpha at the station; default the ship's")
    normal_frame_angle_deg: float | None = Field(None, gt=0, le=90, description="beta' at the station")
    frame_angle_deg: float | None = Field(None, gt=0, le=90, description="beta at the station (beta' from tan b' = tan b cos a)")

    @model_validator(mode="after")
    def _one(self):
        if self.normal_frame_angle_deg is not None and self.frame_angle_deg is not None:
            raise ValueError("give at most one of normal_frame_angle_deg, frame_angle_deg")
        return self


class BowAreaPoint(Strict):
    """A hull point of the bow area for the glancing-impact load (I2.3.2.1), and the bow's stations."""

    x_from_fp_m: float = Field(0.0, ge=0, le=500, description="distance of the point aft of the forward perpendicular [m]")
    waterline_angle_deg: float | None = Field(None, gt=0, le=90, description="alpha at the point; default the ship's")
    normal_frame_angle_deg: float | None = Field(None, gt=0, le=90, description="beta' at the point")
    frame_angle_deg: float | None = Field(None, gt=0, le=90, description="beta at the point (beta' from tan b' = tan b cos a)")
    bow_region_length_m: float | None = Field(
        None, gt=0, le=500, description="length of the UR I2 bow area aft of the FP [m]; default: where the "
        "waterline reaches the breadth (bow.bow_length_m, or B/(2 tan alpha) with B = bow.bow_breadth_m or "
        "Awp/L) plus the data file's bow_region.aft_margin_l L")
    stations: list[BowAreaStation] | None = Field(
        None, min_length=1, max_length=40, description="stations along the bow with their own angles, x increasing; "
        "default: the stem and the mid-length of each bow sub-region, with the ship's alpha and beta' from the stem angle")

    @model_validator(mode="after")
    def _one(self):
        if self.normal_frame_angle_deg is not None and self.frame_angle_deg is not None:
            raise ValueError("give at most one of normal_frame_angle_deg, frame_angle_deg")
        if self.stations is not None:
            xs = [st.x_from_fp_m for st in self.stations]
            if any(b <= a for a, b in zip(xs, xs[1:])):
                raise ValueError("stations: x_from_fp_m must increase strictly from one station to the next")
        return self


class PolarClassRequest(Strict):
    ship: ShipSpec
    polar_class: PolarClass = Field(description="IACS Polar Class PC1 (highest) .. PC7")
    bow: BowGeometry = Field(default_factory=BowGeometry)
    bow_area: BowAreaPoint = Field(
        default_factory=BowAreaPoint,
        description="default: the stem (x = 0 from the FP), beta' from the stem angle as buttock angle",
    )
    stations: int = Field(51, ge=3, le=401, description="stations x/L of the returned distributions")


class ClassFactorsOut(Out):
    cf_c: float
    cf_f: float
    cf_d: float
    cf_dis: float
    cf_l: float


class LongitudinalOut(Out):
    f_ib_mn: float
    f_ib1_mn: float
    f_ib2_mn: float
    governing: str
    k_f: float
    k_h_mn_m: float
    ki: float
    m_i_mnm: float = Field(description="peak design vertical ice bending moment (C_m = 1) [MNm]")
    x_over_l: list[float]
    shear_positive_mn: list[float]
    shear_negative_mn: list[float]
    moment_mnm: list[float]


class BowAreaOut(Out):
    x_from_fp_m: float
    normal_frame_angle_deg: float
    fa1: float
    fa2: float
    fa3: float
    fa: float
    governing: str
    force_mn: float
    aspect_ratio: float
    line_load_mn_m: float
    pressure_mpa: float
    patch_width_m: float
    patch_height_m: float


class RuleDataOut(Out):
    """Which UR I2 tables were used: the data file, its SHA-256 and its own verified flag."""

    path: str = Field(description="the data file read ('<bundled> ...' for the packaged copy)")
    sha256: str = Field(description="SHA-256 of the file's bytes (hex)")
    verified: bool = Field(description="the file's own [rule] verified flag")
    bundled: bool = Field(description="True: the copy shipped with the package (FMAX_RULE_DATA unset)")
    title: str
    revision: str
    source: str
    confidence: str


class IntermediateValue(Out):
    key: str
    symbol: str
    value: float
    unit: str = Field(description="the rule's unit ('-' for none)")
    clause: str = Field(description="the UR I2 paragraph the value comes from (the data file's clause)")
    meaning: str


class FloorOut(Out):
    """A lower limit of the rule: the value given, the limit, the value used and whether the limit applied."""

    key: str
    symbol: str
    given: float
    limit: float
    used: float
    unit: str
    applied: bool
    clause: str


class IntermediateOut(Out):
    """The intermediate values of the UR I2 loads, each with its clause, for a reviewer to check."""

    values: list[IntermediateValue]
    floors: list[FloorOut]
    clauses: list[str] = Field(description="the clauses quoted, in order of first use")


class BowStationOut(Out):
    label: str = Field(description="'stem', 'sub-region i' (its mid-length) or 'station i' (user-given)")
    x_from_fp_m: float
    x_over_l: float
    waterline_angle_deg: float
    normal_frame_angle_deg: float
    fa1: float
    fa2: float
    fa3: float
    fa: float
    governing: str
    force_mn: float
    aspect_ratio: float
    aspect_ratio_floor_applied: bool
    line_load_mn_m: float
    pressure_mpa: float
    patch_width_m: float
    patch_height_m: float


class BowAreaStationsOut(Out):
    """I2.3.2.1 bow-area loads at stations along the bow (the stem and each sub-region's mid-length)."""

    clause: str
    source: str = Field(description="'sub-regions' (default) or 'user' (bow_area.stations)")
    bow_region_length_m: float | None = Field(description="bow area length aft of the FP used for the sub-regions [m]")
    bow_region_basis: str = Field(description="how the bow area length was obtained")
    sub_regions: int | None
    stations: list[BowStationOut]
    max_force_mn: float = Field(description="largest F over the stations [MN]")
    max_line_load_mn_m: float = Field(description="largest Q over the stations [MN/m]")
    max_pressure_mpa: float = Field(description="largest P over the stations [MPa]")


class PolarClassResult(Out):
    polar_class: str
    rule_revision: str
    rule_source: str
    rule_verified: bool = Field(description="the data file's own [rule] verified flag (False for the bundled, secondary-source tables)")
    class_factors: ClassFactorsOut
    longitudinal: LongitudinalOut
    bow_area: BowAreaOut
    rule_data: RuleDataOut | None = None
    intermediate: IntermediateOut | None = None
    bow_area_stations: BowAreaStationsOut | None = None
