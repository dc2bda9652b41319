from django.apps import AppConfig


class SymbolsConfig(AppConfig):
    name = "symbols"
    default_auto_field = "django.db.models.BigAutoField"
    verbose_name = "Buyo-fu symbols"

    def ready(self) -> None:
        from archive import jobs
        from archive.dispatch import SUGGEST_SYMBOLS

        # the sweep looks after suggestions as it does after runs
        jobs.register("symbols.Suggestion", SUGGEST_SYMBOLS)
