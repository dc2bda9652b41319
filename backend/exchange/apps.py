from django.apps import AppConfig


class ExchangeConfig(AppConfig):
    name = "exchange"
    default_auto_field = "django.db.models.BigAutoField"
    verbose_name = "Archive exchange"

    def ready(self) -> None:
        from archive import jobs
        from archive.dispatch import EXPORT_ARCHIVE, IMPORT_ARCHIVE

        jobs.register("exchange.Export", EXPORT_ARCHIVE)
        jobs.register("exchange.Import", IMPORT_ARCHIVE)
