from django.contrib import admin

from exchange.models import Export, Import, Provenance


@admin.register(Export)
class ExportAdmin(admin.ModelAdmin):
    list_display = ("id", "owner", "status", "size_bytes", "created_at", "finished_at")
    list_filter = ("status",)
    readonly_fields = [f.name for f in Export._meta.concrete_fields]


@admin.register(Import)
class ImportAdmin(admin.ModelAdmin):
    list_display = ("id", "owner", "kind", "original_name", "status", "created_at")
    list_filter = ("status", "kind")
    readonly_fields = [f.name for f in Import._meta.concrete_fields]


@admin.register(Provenance)
class ProvenanceAdmin(admin.ModelAdmin):
    """Where imported records came from: their user names on the exporting installation."""

    list_display = ("kind", "record_id", "users", "exported_by", "exported_at", "exporter")
    list_filter = ("kind",)
    search_fields = ("record_id", "exported_by")
    readonly_fields = [f.name for f in Provenance._meta.concrete_fields]
