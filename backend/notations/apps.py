from django.apps import AppConfig


class NotationsConfig(AppConfig):
    name = "notations"
    default_auto_field = "django.db.models.BigAutoField"
    verbose_name = "Scores (舞踊譜)"
