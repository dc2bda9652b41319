from django.apps import AppConfig


class SymbolsConfig(AppConfig):
    name = "symbols"
    default_auto_field = "django.db.models.BigAutoField"
    verbose_name = "Buyo-fu symbols"
