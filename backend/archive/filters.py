from __future__ import annotations

from typing import Any

import django_filters
from django import forms
from django.db.models import Q
from rest_framework.exceptions import ValidationError
from rest_framework.filters import OrderingFilter

from archive.current import current_run_ids
from archive.models import Capture, Primitive, genre_code
from buyofu.body import PARTS
from buyofu.readers import FORMATS

PART_CHOICES = [(p, p) for p in PARTS]
FORMAT_CHOICES = [(f, f) for f in sorted(set(FORMATS.values()))]


class GenreField(forms.CharField):
    """A dotted genre code (``1.6.40``): anything else is refused, so a typo is a 400
    naming the parameter rather than an empty list."""

    default_validators = [genre_code]


class GenreFilter(django_filters.CharFilter):
    field_class = GenreField


class StrictOrderingFilter(OrderingFilter):
    """DRF's ordering, with an unknown field a 400 naming ``ordering`` and the fields it
    takes (DRF drops it, and the list came back in its default order without a word)."""

    def get_ordering(self, request: Any, queryset: Any, view: Any) -> Any:
        raw = request.query_params.get(self.ordering_param)
        if raw:
            terms = [t.strip() for t in raw.split(",") if t.strip()]
            valid = {
                name for name, _ in self.get_valid_fields(queryset, view, {"request": request})
            }
            bad = [t for t in terms if t.lstrip("-") not in valid]
            if bad:
                raise ValidationError(
                    {
                        self.ordering_param: [
                            f"unknown field {bad[0]!r}; expected one of"
                            f" {', '.join(sorted(valid))} (a leading - for descending)"
                        ]
                    }
                )
        return super().get_ordering(request, queryset, view)


class CaptureFilter(django_filters.FilterSet):
    genre = GenreFilter(method="filter_genre", help_text="a genre code and everything under it")
    performer = django_filters.CharFilter(method="filter_performer")
    # case-blind: a curator who typed "Demo" meant the captures tagged "demo"
    tag = django_filters.CharFilter(field_name="tags__name", lookup_expr="iexact", distinct=True)
    owner = django_filters.CharFilter(field_name="owner__username")
    visibility = django_filters.ChoiceFilter(
        choices=[("private", "private"), ("internal", "internal"), ("public", "public")]
    )
    min_duration = django_filters.NumberFilter(field_name="duration_s", lookup_expr="gte")
    max_duration = django_filters.NumberFilter(field_name="duration_s", lookup_expr="lte")
    # not ``format``: that query parameter is DRF's choice of renderer (``?format=json``),
    # so a filter by that name answered 404 for every value but json
    file_format = django_filters.ChoiceFilter(
        field_name="format", choices=FORMAT_CHOICES, help_text="the file's format"
    )

    class Meta:
        model = Capture
        fields = ["genre", "performer", "tag", "owner", "visibility", "file_format"]

    def filter_genre(self, qs: Any, name: str, value: str) -> Any:
        return qs.filter(Q(genre=value) | Q(genre__startswith=value + "."))

    def filter_performer(self, qs: Any, name: str, value: str) -> Any:
        return qs.filter(
            Q(performer_name__icontains=value) | Q(performer_romanized__icontains=value)
        )


class PrimitiveFilter(django_filters.FilterSet):
    capture = django_filters.UUIDFilter(field_name="capture_id")
    run = django_filters.UUIDFilter(field_name="run_id")
    part = django_filters.ChoiceFilter(choices=PART_CHOICES)
    symbol = django_filters.UUIDFilter(
        method="filter_symbol", help_text="members of this symbol (one the reader may see)"
    )
    genre = GenreFilter(
        method="filter_genre", help_text="the capture's genre code and everything under it"
    )
    performer = django_filters.CharFilter(method="filter_performer")
    current = django_filters.ChoiceFilter(
        choices=[("true", "true"), ("false", "false")],
        method="filter_current",
        help_text=(
            "true: only each capture's current run (its newest succeeded automatic run,"
            " archive.current); false or absent: every run, superseded and manual ones too"
        ),
    )
    min_duration = django_filters.NumberFilter(field_name="duration_s", lookup_expr="gte")
    max_duration = django_filters.NumberFilter(field_name="duration_s", lookup_expr="lte")
    window_start = django_filters.NumberFilter(
        method="noop", help_text="time window start (s), with window_end and window"
    )
    window_end = django_filters.NumberFilter(method="noop")
    window = django_filters.ChoiceFilter(
        method="noop",
        choices=[
            ("starts_in", "starts in"),
            ("intersects", "intersects"),
            ("contains", "contains"),
        ],
        help_text="how a primitive relates to [window_start, window_end]: starts_in, intersects (default) or contains (the window contains the primitive)",
    )

    class Meta:
        model = Primitive
        fields = ["capture", "run", "part"]

    def noop(self, qs: Any, name: str, value: Any) -> Any:
        return qs

    def filter_symbol(self, qs: Any, name: str, value: Any) -> Any:
        # the symbols app's reverse relation (archive imports nothing of it); a symbol the
        # reader may not see filters to nothing, as a missing one does
        user = getattr(self.request, "user", None)
        seen = Q(symbol_member__symbol__visibility="public")
        if user is not None and user.is_authenticated:
            if user.is_staff:
                seen = Q()
            else:
                seen = Q(symbol_member__symbol__owner=user) | Q(
                    symbol_member__symbol__visibility__in=["internal", "public"]
                )
        return qs.filter(seen, symbol_member__symbol_id=value)

    def filter_genre(self, qs: Any, name: str, value: str) -> Any:
        return qs.filter(Q(capture__genre=value) | Q(capture__genre__startswith=value + "."))

    def filter_performer(self, qs: Any, name: str, value: str) -> Any:
        return qs.filter(
            Q(capture__performer_name__icontains=value)
            | Q(capture__performer_romanized__icontains=value)
        )

    def filter_current(self, qs: Any, name: str, value: str) -> Any:
        # true or false only: "maybe" was read as false, every run's primitives
        if value != "true":
            return qs
        return qs.filter(run_id__in=current_run_ids(Capture.objects.all()))

    def filter_queryset(self, queryset: Any) -> Any:
        qs = super().filter_queryset(queryset)
        data = self.form.cleaned_data
        a, b = data.get("window_start"), data.get("window_end")
        mode = data.get("window") or "intersects"
        if a is None and b is None:
            return qs
        a = float("-inf") if a is None else float(a)
        b = float("inf") if b is None else float(b)
        if mode == "starts_in":
            return qs.filter(start_s__gte=a, start_s__lt=b)
        if mode == "contains":
            return qs.filter(start_s__gte=a, end_s__lte=b)
        return qs.filter(start_s__lt=b, end_s__gt=a)
